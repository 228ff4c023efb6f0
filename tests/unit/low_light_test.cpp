#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <tuple>

#include "alerts/arbiter.h"
#include "daemon/service.h"
#include "pipeline/runtime/stereo_stages.h"
#include "rig_calibration.h"
#include "tools/scenegen/presets.h"
#include "tools/scenegen/render.h"

namespace stepguard::low_light_test {
namespace {

// The curb walk's floor as the stages see it, lit as rendered or dimmed to `gain` of it
// with the sensor's own noise on top (a corridor at night: a few grey levels of texture
// under read and shot noise of about as many, independent in the two cameras), through
// the real matcher, then the arbiter: dark frames are not read (the matcher's disparities
// there are noise that reads as drop-offs: a danger, without the gate) and are told as
// "too dark"; lit frames go on being read.
TEST(LowLight, DarkFramesTheMatcherCannotReadAreToldAsTooDark) {
  scenegen::Scene scene = scenegen::preset("curb-12cm");
  scenegen::set_resolution(scene, 320, 240);
  const scenegen::Renderer renderer(scene);
  Config config;
  config.rectifier = {320, 240};
  config.mount.camera_height_m = scene.rig.camera_height_m;
  config.mount.tilt_deg = scene.rig.tilt_deg;
  const PipelineParams p = pipeline_params(config, testing::rig_calibration(scene.rig));
  StereoStages stages(p);
  Arbiter arbiter(config.arbiter);

  StereoFrame frame;
  DisparityFrame disparity;
  HazardReport report;
  std::optional<CueEvent> fault;
  cv::RNG rng(20261218);
  cv::Mat noise_left, noise_right;
  auto look = [&](double gain, std::uint64_t index) {
    const double edge_z = scene.edges.front().z_m;
    const scenegen::StereoPair pair = renderer.render(renderer.pose_at(0.0, edge_z - 3.0), index);
    const double noise_sigma = gain < 1.0 ? 3.0 : 0.0;
    for (auto [image, out, noise] : {std::tuple{&pair.left, &frame.left, &noise_left},
                                     std::tuple{&pair.right, &frame.right, &noise_right}}) {
      image->convertTo(*noise, CV_32F, gain);
      cv::Mat sensor(noise->size(), CV_32F);
      rng.fill(sensor, cv::RNG::NORMAL, 0.0, noise_sigma);
      *noise += sensor;
      noise->convertTo(*out, CV_8U);  // saturating, as the sensor's ADC
    }
    frame.index = index;
    frame.t_ns = frame.t_mono_ns = static_cast<std::int64_t>(index) * 50'000'000;
    stages.match(frame, disparity);
    stages.perceive(disparity, report);
    if (auto event = arbiter.update(report, frame.t_ns)) {
      fault = event;
    }
  };
  std::uint64_t index = 0;
  for (; index < 10; ++index) {
    look(1.0, index);
  }
  EXPECT_EQ(report.dropoff.state, DropOffState::kSafe);
  EXPECT_GT(report.mean_grey, config.arbiter.dark_grey_level);
  const double lit_grey = report.mean_grey;
  for (; index < 40 && !fault; ++index) {
    look(0.02, index);
  }
  EXPECT_LT(report.mean_grey, config.arbiter.dark_grey_level);
  EXPECT_NEAR(report.mean_grey, 0.02 * lit_grey, 2.0);  // noise clipped at black lifts it
  ASSERT_TRUE(fault.has_value()) << "dimmed frames were read as "
                                 << to_string(report.dropoff.state);
  EXPECT_EQ(fault->cue, Cue::kFault);
  EXPECT_EQ(fault->fault, FaultKind::kTooDark);
  // About fault_after_s of dark frames at 20 Hz, not more.
  EXPECT_LE(index - 10, 1 + static_cast<std::uint64_t>(config.arbiter.fault_after_s * 20.0) + 5);
  // Light again: read, and the fault clears once held hold_s (0.6 s).
  fault.reset();
  std::string states;
  for (int i = 0; i < 20; ++i, ++index) {
    look(1.0, index);
    states += std::string(to_string(report.dropoff.state)) + " ";
  }
  ASSERT_TRUE(fault.has_value()) << states;
  EXPECT_EQ(fault->cue, Cue::kNone);
}

}  // namespace
}  // namespace stepguard::low_light_test
