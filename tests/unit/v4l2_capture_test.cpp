// Live capture: the grey conversion and live pairing on frames built here, the V4L2
// errors a host without cameras can show, and (V4l2Vivid*, where STEPGUARD_VIVID names
// the vivid platform device, as in the test VM of tests/vm) the real driver: format
// negotiation and refusal, driver timestamps, pairing of two devices, and a device
// removed mid-stream and brought back.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/device_error.h"
#include "drivers/grey_converter.h"
#include "drivers/v4l2_camera.h"
#include "drivers/v4l2_stereo_source.h"
#include "pipeline/runtime/live_pairing.h"

namespace stepguard::v4l2_capture_test {
namespace {

cv::Mat test_pattern(cv::Size size, int seed) {
  cv::Mat image(size, CV_8UC1);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(image, image, cv::Size(5, 5), 1.5);  // JPEG-friendly, still textured
  return image;
}

TEST(GreyConverter, GreyRowsWithDriverPaddingAreCopiedWithoutThePadding) {
  const cv::Mat grey = test_pattern({64, 48}, 1);
  const std::size_t stride = 80;  // a driver aligning rows to 16 bytes
  std::vector<std::uint8_t> buffer(stride * 48, 0xEE);
  for (int y = 0; y < 48; ++y) {
    std::copy_n(grey.ptr(y), 64, buffer.data() + static_cast<std::size_t>(y) * stride);
  }
  GreyConverter converter(CameraPixelFormat::kGrey, {64, 48});
  cv::Mat out(48, 64, CV_8UC1);
  converter.convert(buffer, stride, out);
  EXPECT_EQ(cv::norm(out, grey, cv::NORM_INF), 0.0);
}

TEST(GreyConverter, YuyvKeepsTheLumaAndIgnoresTheChroma) {
  const cv::Mat luma = test_pattern({64, 48}, 2);
  std::vector<std::uint8_t> buffer(64 * 2 * 48);
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) {
      const std::size_t at = (static_cast<std::size_t>(y) * 64 + static_cast<std::size_t>(x)) * 2;
      buffer[at] = luma.at<std::uint8_t>(y, x);
      buffer[at + 1] = static_cast<std::uint8_t>(x % 2 == 0 ? 40 : 220);  // U, V
    }
  }
  GreyConverter converter(CameraPixelFormat::kYuyv, {64, 48});
  cv::Mat out(48, 64, CV_8UC1);
  converter.convert(buffer, 128, out);
  EXPECT_EQ(cv::norm(out, luma, cv::NORM_INF), 0.0);
}

TEST(GreyConverter, SideBySideFramesAreSplitIntoTheirViews) {
  const cv::Mat left = test_pattern({40, 30}, 3);
  const cv::Mat right = test_pattern({40, 30}, 4);
  cv::Mat whole;
  cv::hconcat(left, right, whole);
  std::vector<std::uint8_t> yuyv(80 * 2 * 30, 128);
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 80; ++x) {
      yuyv[(static_cast<std::size_t>(y) * 80 + static_cast<std::size_t>(x)) * 2] =
          whole.at<std::uint8_t>(y, x);
    }
  }
  for (const CameraPixelFormat format : {CameraPixelFormat::kGrey, CameraPixelFormat::kYuyv}) {
    GreyConverter converter(format, {80, 30});
    cv::Mat out_left(30, 40, CV_8UC1);
    cv::Mat out_right(30, 40, CV_8UC1);
    if (format == CameraPixelFormat::kGrey) {
      converter.convert({whole.data, whole.total()}, 80, out_left, &out_right);
    } else {
      converter.convert(yuyv, 160, out_left, &out_right);
    }
    EXPECT_EQ(cv::norm(out_left, left, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(out_right, right, cv::NORM_INF), 0.0);
  }
}

TEST(GreyConverter, MjpegDecodesToTheLumaOfTheImage) {
  const cv::Mat grey = test_pattern({160, 120}, 5);
  cv::Mat colour;
  cv::cvtColor(grey, colour, cv::COLOR_GRAY2BGR);  // a webcam's MJPEG is YCbCr 4:2:2
  std::vector<std::uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", colour, jpeg, {cv::IMWRITE_JPEG_QUALITY, 95}));
  const cv::Mat reference = cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE);
  GreyConverter converter(CameraPixelFormat::kMjpeg, {160, 120});
  cv::Mat out(120, 160, CV_8UC1);
  converter.convert(jpeg, 0, out);
  // Straight to grey, as cv::imdecode's grey decode: the same luma, bit for bit.
  EXPECT_EQ(cv::norm(out, reference, cv::NORM_INF), 0.0);

  cv::Mat left(120, 80, CV_8UC1);
  cv::Mat right(120, 80, CV_8UC1);
  converter.convert(jpeg, 0, left, &right);
  EXPECT_EQ(cv::norm(left, out.colRange(0, 80), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(right, out.colRange(80, 160), cv::NORM_INF), 0.0);
}

TEST(GreyConverter, FramesThatDoNotFitAreRefusedWithTheReason) {
  GreyConverter yuyv(CameraPixelFormat::kYuyv, {64, 48});
  cv::Mat out(48, 64, CV_8UC1);
  std::vector<std::uint8_t> short_frame(64 * 2 * 47);
  try {
    yuyv.convert(short_frame, 128, out);
    FAIL() << "a short frame was converted";
  } catch (const DeviceError& e) {
    EXPECT_FALSE(e.lost());
    EXPECT_NE(std::string(e.what()).find("shorter than the 6144"), std::string::npos) << e.what();
  }

  GreyConverter mjpeg(CameraPixelFormat::kMjpeg, {64, 48});
  const std::vector<std::uint8_t> not_jpeg(500, 0x42);
  EXPECT_THROW(mjpeg.convert(not_jpeg, 0, out), DeviceError);
  std::vector<std::uint8_t> other_size;
  ASSERT_TRUE(cv::imencode(".jpg", test_pattern({32, 24}, 6), other_size));
  try {
    mjpeg.convert(other_size, 0, out);
    FAIL() << "a 32x24 JPEG was taken for a 64x48 one";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("JPEG is 32x24, not 64x48"), std::string::npos)
        << e.what();
  }
  // After refusals the decoder still works.
  std::vector<std::uint8_t> good;
  ASSERT_TRUE(cv::imencode(".jpg", test_pattern({64, 48}, 7), good));
  EXPECT_NO_THROW(mjpeg.convert(good, 0, out));
}

TEST(LivePairing, FramesWithinToleranceAreOneInstantAndTheOlderOfTwoOthersIsDropped) {
  constexpr std::int64_t ms = 1'000'000;
  EXPECT_EQ(pair_live(100 * ms, 102 * ms, 5 * ms), LivePairing::kPair);
  EXPECT_EQ(pair_live(102 * ms, 100 * ms, 5 * ms), LivePairing::kPair);
  EXPECT_EQ(pair_live(100 * ms, 105 * ms, 5 * ms), LivePairing::kPair);  // inclusive
  EXPECT_EQ(pair_live(100 * ms, 106 * ms, 5 * ms), LivePairing::kDropLeft);
  EXPECT_EQ(pair_live(140 * ms, 106 * ms, 5 * ms), LivePairing::kDropRight);
}

TEST(V4l2Camera, AMissingNodeIsALossAndAFileThatIsNoCameraIsRefused) {
  try {
    V4l2Camera camera(
        V4l2Request{"/dev/video-stepguard-none", CameraPixelFormat::kGrey, {320, 240}, 30.0, 4});
    FAIL() << "opened a device that does not exist";
  } catch (const DeviceError& e) {
    EXPECT_TRUE(e.lost());  // it may be plugged in later
    EXPECT_NE(std::string(e.what()).find("/dev/video-stepguard-none: cannot open"),
              std::string::npos)
        << e.what();
  }
  try {
    V4l2Camera camera(V4l2Request{"/dev/null", CameraPixelFormat::kGrey, {320, 240}, 30.0, 4});
    FAIL() << "took /dev/null for a camera";
  } catch (const DeviceError& e) {
    EXPECT_FALSE(e.lost());
    EXPECT_NE(std::string(e.what()).find("/dev/null: not a V4L2 device"), std::string::npos)
        << e.what();
  }
}

TEST(V4l2StereoSource, CamerasMissingAtStartAreAFaultAndTheSourceWaitsForThem) {
  CameraParams params;
  params.left_device = "/dev/video-stepguard-left";
  params.right_device = "/dev/video-stepguard-right";
  params.width_px = 320;
  params.height_px = 240;
  std::vector<CameraEvent> events;
  V4l2StereoSource source(params, [&](const CameraEvent& e) { events.push_back(e); });
  ASSERT_EQ(events.size(), 1U);
  EXPECT_TRUE(events[0].lost);
  EXPECT_EQ(events[0].device, params.left_device);
  EXPECT_FALSE(source.streaming());
  EXPECT_EQ(source.frame_size(), cv::Size(320, 240));
  // read() keeps trying until cancelled, then returns without a frame and without
  // reporting the loss again.
  StereoFrame frame;
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    source.cancel();
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(source.read(frame));
  stopper.join();
  // Cancelled 0.4 s in: a bound for a hang, not a timing (a loaded machine is slow).
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));
  EXPECT_EQ(events.size(), 1U);
  EXPECT_EQ(source.stats().losses.load(), 1U);
}

// ---- On the real driver (the test VM loads vivid with two capture devices) ----

const char* vivid_platform_device() {
  return std::getenv("STEPGUARD_VIVID");
}

#define SKIP_WITHOUT_VIVID()                                                                \
  if (vivid_platform_device() == nullptr) {                                                 \
    GTEST_SKIP() << "no vivid devices here (the test VM of tests/vm sets STEPGUARD_VIVID)"; \
  }

std::int64_t now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

// vivid's webcam input offers 320x180 at up to 60 frames/s.
CameraParams vivid_pair(CameraPixelFormat format) {
  CameraParams params;
  params.left_device = "/dev/video0";
  params.right_device = "/dev/video1";
  params.pixel_format = format;
  params.width_px = 320;
  params.height_px = 180;
  params.fps = 30.0;
  params.pair_tolerance_ms = 17.0;  // two free-running devices: half a frame period
  return params;
}

void write_sysfs(const std::string& path, const std::string& value) {
  std::ofstream file(path);
  file << value;
  file.flush();
  ASSERT_TRUE(file.good()) << "cannot write " << value << " to " << path;
}

TEST(V4l2Vivid, NegotiatesTheAskedFormatAndRefusesOneTheDriverLacksByName) {
  SKIP_WITHOUT_VIVID();
  for (const CameraPixelFormat format : {CameraPixelFormat::kGrey, CameraPixelFormat::kYuyv}) {
    V4l2Camera camera(V4l2Request{"/dev/video0", format, {320, 180}, 30.0, 4});
    EXPECT_EQ(camera.driver(), "vivid");
    EXPECT_GE(camera.bytes_per_line(), format == CameraPixelFormat::kYuyv ? 640U : 320U);
    EXPECT_NEAR(camera.fps(), 30.0, 0.5);
  }
  try {
    V4l2Camera camera(V4l2Request{"/dev/video0", CameraPixelFormat::kMjpeg, {320, 180}, 30.0, 4});
    FAIL() << "vivid gave MJPEG";
  } catch (const DeviceError& e) {
    const std::string what = e.what();
    EXPECT_FALSE(e.lost());
    EXPECT_NE(what.find("asked for MJPG 320x180, the driver gives"), std::string::npos) << what;
    EXPECT_NE(what.find("YUYV"), std::string::npos) << what;  // among the formats it offers
    std::printf("refused: %s\n", what.c_str());
  }
  try {
    V4l2Camera camera(V4l2Request{"/dev/video0", CameraPixelFormat::kGrey, {333, 200}, 30.0, 4});
    FAIL() << "vivid's webcam gave 333x200";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("asked for GREY 333x200"), std::string::npos) << e.what();
  }
}

TEST(V4l2Vivid, PairsTwoDevicesAtTheirFrameRateWithDriverTimestamps) {
  SKIP_WITHOUT_VIVID();
  for (const CameraPixelFormat format : {CameraPixelFormat::kGrey, CameraPixelFormat::kYuyv}) {
    V4l2StereoSource source(vivid_pair(format), {});
    ASSERT_TRUE(source.streaming());
    StereoFrame frame;
    std::vector<std::int64_t> t_ns;
    std::vector<double> latency_ms;
    std::vector<double> hold_ms;
    constexpr int kPairs = 150;  // 5 s at 30 frames/s
    for (int i = 0; i < kPairs; ++i) {
      ASSERT_TRUE(source.read(frame));
      const std::int64_t delivered = now_ns();
      ASSERT_EQ(frame.left.size(), cv::Size(320, 180));
      ASSERT_EQ(frame.right.size(), cv::Size(320, 180));
      EXPECT_EQ(frame.index, static_cast<std::uint64_t>(i));
      EXPECT_EQ(frame.t_mono_ns, frame.t_ns);
      latency_ms.push_back(static_cast<double>(delivered - frame.t_ns) * 1e-6);
      hold_ms.push_back(static_cast<double>(source.stats().last_hold_ns.load()) * 1e-6);
      t_ns.push_back(frame.t_ns);
      EXPECT_GT(cv::countNonZero(frame.left), 0);  // vivid's test pattern, not blank
    }
    for (std::size_t i = 1; i < t_ns.size(); ++i) {
      ASSERT_GT(t_ns[i], t_ns[i - 1]) << "timestamps not increasing at pair " << i;
    }
    const double span_s = static_cast<double>(t_ns.back() - t_ns.front()) * 1e-9;
    const double pairs_per_s = static_cast<double>(kPairs - 1) / span_s;
    std::sort(latency_ms.begin(), latency_ms.end());
    std::sort(hold_ms.begin(), hold_ms.end());
    const CaptureStats& stats = source.stats();
    std::printf(
        "%s: %d pairs at %.2f pairs/s; driver timestamp to pipeline median %.2f ms, p99 %.2f "
        "ms; frame ready to pipeline median %.2f ms, p99 %.2f ms, max %.2f ms; unpaired %llu, "
        "superseded %llu, driver dropped %llu\n",
        format == CameraPixelFormat::kGrey ? "GREY" : "YUYV", kPairs, pairs_per_s,
        latency_ms[latency_ms.size() / 2], latency_ms[latency_ms.size() * 99 / 100],
        hold_ms[hold_ms.size() / 2], hold_ms[hold_ms.size() * 99 / 100], hold_ms.back(),
        static_cast<unsigned long long>(stats.unpaired.load()),
        static_cast<unsigned long long>(stats.superseded.load()),
        static_cast<unsigned long long>(stats.driver_dropped.load()));
    // The figures above are measures; what must hold at any load is checked. A slow or
    // loaded VM reads late and takes the newest instant, so pairs are skipped (fewer per
    // second of driver time), never more than the devices' 30 frames/s.
    EXPECT_GT(pairs_per_s, 3.0);
    EXPECT_LT(pairs_per_s, 33.0);
    // The newest instant is handed over: a pair is about two frames old unloaded, and
    // never as old as a second. (vivid stamps a frame with the end of its period, computed
    // as it starts filling it: its stamps run up to one period ahead of the clock, so these
    // figures are negative.)
    EXPECT_LT(std::abs(latency_ms[latency_ms.size() / 2]), 1000.0);
    // Most frames pair: no more dropped unpaired than pairs delivered (under load 38 of
    // about 190 frames were; a pairing that fails drops nearly all of them).
    EXPECT_LE(stats.unpaired.load(), static_cast<std::uint64_t>(kPairs));
  }
}

TEST(V4l2Vivid, ACameraRemovedMidStreamIsReportedAtOnceAndStreamsAgainWhenItReturns) {
  SKIP_WITHOUT_VIVID();
  const std::string driver = "/sys/bus/platform/drivers/vivid/";
  std::mutex mutex;
  std::vector<std::pair<CameraEvent, std::int64_t>> events;
  V4l2StereoSource source(vivid_pair(CameraPixelFormat::kGrey), [&](const CameraEvent& e) {
    std::lock_guard lock(mutex);
    events.emplace_back(e, now_ns());
  });
  ASSERT_TRUE(source.streaming());
  std::vector<std::int64_t> read_at;  // the reader's until it is joined
  std::atomic<int> frames_read{0};
  std::thread reader([&] {
    StereoFrame frame;
    while (source.read(frame)) {
      read_at.push_back(now_ns());
      ++frames_read;
    }
  });
  // Each step waits for what the one before should bring (or 30 s), so a slow or loaded VM
  // takes longer, not differently.
  const auto eventually = [](auto&& done) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!done() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  };
  const auto event_count = [&] {
    std::lock_guard lock(mutex);
    return events.size();
  };
  eventually([&] { return frames_read.load() > 15; });
  const std::int64_t removed = now_ns();
  write_sysfs(driver + "unbind", vivid_platform_device());  // both devices vanish
  eventually([&] { return event_count() >= 1; });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // gone a while, retrying
  const std::int64_t returned = now_ns();
  write_sysfs(driver + "bind", vivid_platform_device());
  eventually([&] { return event_count() >= 2; });
  const int at_return = frames_read.load();
  eventually([&] { return frames_read.load() > at_return + 30; });
  source.cancel();
  reader.join();

  std::lock_guard lock(mutex);
  ASSERT_EQ(events.size(), 2U) << "expected one loss and one recovery";
  EXPECT_TRUE(events[0].first.lost);
  EXPECT_FALSE(events[1].first.lost);
  const double loss_after_ms = static_cast<double>(events[0].second - removed) * 1e-6;
  const double back_after_ms = static_cast<double>(events[1].second - returned) * 1e-6;
  std::printf("lost %.0f ms after removal (%s: %s); streaming %.0f ms after return\n",
              loss_after_ms, events[0].first.device.c_str(), events[0].first.reason.c_str(),
              back_after_ms);
  // Ten times what they take unloaded: bounds that catch a loss never seen or a reopen
  // that stopped trying, not timings.
  EXPECT_LT(loss_after_ms, 10000.0);
  EXPECT_LT(back_after_ms, 30000.0);  // the backoff is at most reopen_max_s (2 s)
  const auto before =
      std::count_if(read_at.begin(), read_at.end(), [&](std::int64_t t) { return t < removed; });
  const auto after = std::count_if(read_at.begin(), read_at.end(),
                                   [&](std::int64_t t) { return t > events[1].second; });
  EXPECT_GT(before, 15);
  EXPECT_GT(after, 30) << "frames did not resume after the camera returned";
  EXPECT_EQ(source.stats().losses.load(), 1U);
  EXPECT_EQ(source.stats().reopens.load(), 1U);
}

}  // namespace
}  // namespace stepguard::v4l2_capture_test
