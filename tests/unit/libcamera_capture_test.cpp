// libcamera capture: here, with no camera, the real camera manager reports the missing
// camera as a loss naming what it has; in the test VM (tests/vm loads vimc, the kernel's
// virtual media-controller camera, which libcamera's vimc pipeline drives, and sets
// STEPGUARD_VIMC) a side-by-side stream in packed BGR, its timestamps and a refused
// format.

#include <gtest/gtest.h>

#include <algorithm>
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

#include "drivers/device_error.h"
#include "drivers/libcamera_stereo_source.h"

namespace stepguard::libcamera_capture_test {
namespace {

TEST(LibcameraSource, AMissingCameraIsALossNamingTheCamerasThere) {
  if (std::getenv("STEPGUARD_VIMC") != nullptr) {
    GTEST_SKIP() << "this machine has a camera";
  }
  CameraParams params;
  params.left_device = "stepguard-no-such-camera";
  params.layout = CameraLayout::kSideBySide;
  params.width_px = 320;
  params.height_px = 240;
  std::vector<CameraEvent> events;
  LibcameraStereoSource source(params, [&](const CameraEvent& e) { events.push_back(e); });
  ASSERT_EQ(events.size(), 1U);
  EXPECT_TRUE(events[0].lost);
  EXPECT_NE(events[0].reason.find("libcamera: no camera 'stepguard-no-such-camera'"),
            std::string::npos)
      << events[0].reason;
  EXPECT_FALSE(source.streaming());
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    source.cancel();
  });
  StereoFrame frame;
  EXPECT_FALSE(source.read(frame));  // retried (a new camera manager each time) until cancelled
  stopper.join();
  EXPECT_EQ(events.size(), 1U);
}

// ---- On vimc in the test VM ----

std::int64_t now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

CameraParams vimc_side_by_side() {
  CameraParams params;
  params.left_device = "0";  // the first (only) camera libcamera lists
  params.layout = CameraLayout::kSideBySide;
  params.pixel_format = CameraPixelFormat::kBgr24;  // libcamera's RGB888, vimc's output
  // libcamera's vimc pipeline takes sizes in multiples of 6 (its scaler's x3 and the
  // sensor's 2-pixel alignment): 624x240 frames, two 312x240 views.
  params.width_px = 312;
  params.height_px = 240;
  params.fps = 30.0;
  params.frame_timeout_s = 0.5;
  return params;
}

TEST(LibcameraVimc, StreamsSideBySideGreyViewsWithDriverTimestamps) {
  if (std::getenv("STEPGUARD_VIMC") == nullptr) {
    GTEST_SKIP() << "no vimc here (the test VM of tests/vm sets STEPGUARD_VIMC)";
  }
  LibcameraStereoSource source(vimc_side_by_side(), {});
  ASSERT_TRUE(source.streaming());
  StereoFrame frame;
  std::vector<std::int64_t> t_ns;
  for (int i = 0; i < 60; ++i) {
    ASSERT_TRUE(source.read(frame));
    ASSERT_EQ(frame.left.size(), cv::Size(312, 240));
    ASSERT_EQ(frame.right.size(), cv::Size(312, 240));
    t_ns.push_back(frame.t_ns);
  }
  for (std::size_t i = 1; i < t_ns.size(); ++i) {
    ASSERT_GT(t_ns[i], t_ns[i - 1]);
  }
  const double rate = 59.0 / (static_cast<double>(t_ns.back() - t_ns.front()) * 1e-9);
  const double age_ms = static_cast<double>(now_ns() - t_ns.back()) * 1e-6;
  std::printf("libcamera vimc: 60 side-by-side frames at %.1f frames/s, last %.1f ms old\n", rate,
              age_ms);
  EXPECT_GT(cv::countNonZero(frame.left), 0);
  EXPECT_LT(std::abs(age_ms), 1000.0);  // CLOCK_MONOTONIC stamps, this instant's
}

TEST(LibcameraVimc, RefusesAFormatTheCameraLacksByName) {
  if (std::getenv("STEPGUARD_VIMC") == nullptr) {
    GTEST_SKIP() << "no vimc here (the test VM of tests/vm sets STEPGUARD_VIMC)";
  }
  CameraParams params = vimc_side_by_side();
  params.pixel_format = CameraPixelFormat::kMjpeg;
  try {
    LibcameraStereoSource source(params, {});
    FAIL() << "vimc gave MJPEG";
  } catch (const DeviceError& e) {
    EXPECT_FALSE(e.lost());
    EXPECT_NE(std::string(e.what()).find("asked for MJPEG"), std::string::npos) << e.what();
    std::printf("refused: %s\n", e.what());
  }
}

// Not tested here: vimc unbound mid-stream. libcamera 0.0.3 in this VM never hears of
// the removal (no disconnected signal reaches the source within a second of the frames
// stopping), and stopping a camera whose device has vanished aborts the process inside
// libcamera (an assertion in PipelineHandler::stop()). The source reports the loss before
// it stops the camera, so the fault reaches the person first; the V4L2 backend's removal
// test (V4l2Vivid) covers the source's side of the contract.

}  // namespace
}  // namespace stepguard::libcamera_capture_test
