// The property the fail-safe rule asks of the whole pipeline: where the cameras give no
// readable depth, no frame reads as safe. Pairs without texture (black, white, uniform
// grey), with texture only along the rows (nothing to match along them), and pairs whose
// two views are unrelated noise, each fed to the stages of the curb walk's rig for 40
// frames: the drop-off state of every frame is unknown, warning or danger, never safe.
// (The fuzz targets hold the other half of the property: a calibration or config that
// loads gives finite geometry.)

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "daemon/service.h"
#include "pipeline/runtime/stereo_stages.h"
#include "rig_calibration.h"
#include "tools/scenegen/presets.h"

namespace stepguard::no_depth_test {
namespace {

struct NoDepth {
  std::string name;
  std::function<void(cv::Mat& left, cv::Mat& right, cv::RNG& rng)> fill;
  // Told unknown at least once: pairs without texture. Unrelated noise matches by chance
  // into disparities that read as drop-offs (a warning or danger: never safe).
  bool told_unknown = true;
};

class NoReadableDepth : public ::testing::TestWithParam<NoDepth> {};

TEST_P(NoReadableDepth, NeverReadsAsSafe) {
  scenegen::Scene scene = scenegen::preset("curb-12cm");
  scenegen::set_resolution(scene, 320, 240);
  Config config;
  config.rectifier = {320, 240};
  config.mount.camera_height_m = scene.rig.camera_height_m;
  config.mount.tilt_deg = scene.rig.tilt_deg;
  StereoStages stages(pipeline_params(config, testing::rig_calibration(scene.rig)));
  StereoFrame frame;
  frame.left.create(240, 320, CV_8UC1);
  frame.right.create(240, 320, CV_8UC1);
  DisparityFrame disparity;
  HazardReport report;
  cv::RNG rng(20261222);
  int unknown = 0;
  for (std::uint64_t i = 0; i < 40; ++i) {
    GetParam().fill(frame.left, frame.right, rng);
    frame.index = i;
    frame.t_ns = frame.t_mono_ns = static_cast<std::int64_t>(i) * 50'000'000;
    stages.match(frame, disparity);
    stages.perceive(disparity, report);
    EXPECT_NE(report.dropoff.state, DropOffState::kSafe) << "frame " << i;
    unknown += report.dropoff.state == DropOffState::kUnknown ? 1 : 0;
  }
  if (GetParam().told_unknown) {
    EXPECT_GT(unknown, 0) << "no frame was told unknown";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Pairs, NoReadableDepth,
    ::testing::Values(NoDepth{"Black", [](cv::Mat& l, cv::Mat& r, cv::RNG&) { l = 0, r = 0; }},
                      NoDepth{"White", [](cv::Mat& l, cv::Mat& r, cv::RNG&) { l = 255, r = 255; }},
                      NoDepth{"Grey", [](cv::Mat& l, cv::Mat& r, cv::RNG&) { l = 128, r = 128; }},
                      NoDepth{"RowStripes",
                              [](cv::Mat& l, cv::Mat& r, cv::RNG&) {
                                for (int y = 0; y < l.rows; ++y) {
                                  l.row(y) = (y / 3) % 2 != 0 ? 200 : 40;
                                }
                                l.copyTo(r);
                              }},
                      NoDepth{"UnrelatedNoise",
                              [](cv::Mat& l, cv::Mat& r, cv::RNG& rng) {
                                rng.fill(l, cv::RNG::UNIFORM, 0, 256);
                                rng.fill(r, cv::RNG::UNIFORM, 0, 256);
                              },
                              false}),
    [](const ::testing::TestParamInfo<NoDepth>& pair) { return pair.param.name; });

}  // namespace
}  // namespace stepguard::no_depth_test
