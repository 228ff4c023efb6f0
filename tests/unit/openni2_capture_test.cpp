// The OpenNI2 depth camera source against the real libOpenNI2 and its DummyDevice driver
// (a 320x240 depth stream at 30 fps). OpenNI2 starts every driver in its repository, and
// with all of Debian's it crashes in this container; the device VM (tests/vm) points its
// OpenNI.ini at the dummy driver alone and sets STEPGUARD_OPENNI2=Dummy.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

#include "drivers/device_error.h"
#include "drivers/openni2_depth_source.h"
#include "pipeline/runtime/clock.h"

namespace stepguard::openni2_capture_test {
namespace {

#define SKIP_WITHOUT_OPENNI2()                                                                 \
  if (std::getenv("STEPGUARD_OPENNI2") == nullptr) {                                           \
    GTEST_SKIP() << "no OpenNI2 device here (the test VM of tests/vm sets STEPGUARD_OPENNI2)"; \
  }

DepthParams dummy(int width = 320, int height = 240) {
  DepthParams p;
  p.device = std::getenv("STEPGUARD_OPENNI2") ? std::getenv("STEPGUARD_OPENNI2") : "";
  p.width_px = width;
  p.height_px = height;
  p.fps = 30.0;
  return p;
}

TEST(Openni2Dummy, StreamsDepthFramesAtTheDevicesRateWithItsTimestamps) {
  SKIP_WITHOUT_OPENNI2();
  std::vector<CameraEvent> events;
  Openni2DepthSource source(dummy(), CameraParams{},
                            [&](const CameraEvent& e) { events.push_back(e); });
  ASSERT_TRUE(source.streaming());
  EXPECT_TRUE(events.empty());
  EXPECT_EQ(source.frame_size(), cv::Size(320, 240));
  StereoFrame frame;
  std::vector<std::int64_t> t_ns, arrived_ns;
  for (int i = 0; i < 45; ++i) {
    ASSERT_TRUE(source.read(frame)) << i;
    t_ns.push_back(frame.t_ns);
    arrived_ns.push_back(frame.t_mono_ns);
    ASSERT_EQ(frame.depth.type(), CV_16UC1);
    ASSERT_EQ(frame.depth.size(), cv::Size(320, 240));
    EXPECT_EQ(frame.depth_units_per_m, 1000.0);  // PIXEL_FORMAT_DEPTH_1_MM
    EXPECT_EQ(frame.index, static_cast<std::uint64_t>(i));
  }
  // The dummy's first row is 2 m, its disc about 1 m on a floor of no readings.
  EXPECT_EQ(cv::countNonZero(frame.depth.row(0) != 2000), 0);
  EXPECT_LT(cv::countNonZero(frame.depth), 320 + 400);
  EXPECT_TRUE(frame.left.empty()) << "the dummy registers no colour to its depth";
  EXPECT_TRUE(frame.right.empty());
  // Device timestamps: frameId * 33 ms.
  for (std::size_t i = 1; i < t_ns.size(); ++i) {
    EXPECT_EQ((t_ns[i] - t_ns[i - 1]) % 33'000'000, 0) << i;
    EXPECT_GT(t_ns[i], t_ns[i - 1]);
  }
  const double seconds = static_cast<double>(arrived_ns.back() - arrived_ns.front()) * 1e-9;
  const double fps = static_cast<double>(arrived_ns.size() - 1) / seconds;
  std::printf("OpenNI2 dummy: %.1f frames/s, %llu delivered, %llu dropped by the driver\n", fps,
              static_cast<unsigned long long>(source.stats().delivered.load()),
              static_cast<unsigned long long>(source.stats().driver_dropped.load()));
  // Arrival times carry the reader's delays: a loaded machine reads late (and the driver
  // drops what it missed), so only what holds at any load is checked: frames come, at no
  // more than the device's 30 a second (its timestamps above are 33 ms apart or more).
  EXPECT_GT(fps, 3.0);
  EXPECT_LT(fps, 36.0);
  EXPECT_EQ(source.stats().delivered.load(), 45U);
}

TEST(Openni2Dummy, RefusesAModeTheDeviceLacksByName) {
  SKIP_WITHOUT_OPENNI2();
  try {
    Openni2DepthSource source(dummy(640, 480), CameraParams{}, {});
    FAIL() << "no error";
  } catch (const DeviceError& e) {
    const std::string message = e.what();
    std::printf("refused: %s\n", message.c_str());
    EXPECT_FALSE(e.lost());
    EXPECT_NE(message.find("asked for depth 640x480 at 30 Hz, it gives 320x240 at 30 Hz"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("depth.width_px"), std::string::npos) << message;
  }
}

TEST(Openni2Dummy, ADeviceThatIsNotThereIsALossAndTheSourceWaitsForIt) {
  SKIP_WITHOUT_OPENNI2();
  DepthParams missing = dummy();
  missing.device = "NoSuchDevice";
  std::mutex mutex;
  std::vector<CameraEvent> events;
  Openni2DepthSource source(missing, CameraParams{}, [&](const CameraEvent& e) {
    std::lock_guard lock(mutex);
    events.push_back(e);
  });
  EXPECT_FALSE(source.streaming());
  {
    std::lock_guard lock(mutex);
    ASSERT_EQ(events.size(), 1U);
    EXPECT_TRUE(events[0].lost);
    EXPECT_EQ(events[0].device, "NoSuchDevice");
  }
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    source.cancel();
  });
  const std::int64_t start = monotonic_ns();
  StereoFrame frame;
  EXPECT_FALSE(source.read(frame));  // reopening with backoff until cancelled
  canceller.join();
  // Cancelled 0.7 s in: a bound for a hang, not a timing (a loaded machine is slow).
  EXPECT_LT(monotonic_ns() - start, 20'000'000'000);
  std::lock_guard lock(mutex);
  EXPECT_EQ(events.size(), 1U) << "one loss is told once";
  EXPECT_EQ(source.stats().losses.load(), 1U);
}

}  // namespace
}  // namespace stepguard::openni2_capture_test
