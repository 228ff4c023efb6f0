// A rig that cannot resolve the drop-off margin says so instead of crying danger (issue 23):
// a 30 mm baseline at 102x76 moves the floor's disparity by about 0.13 px for the 4 cm
// margin at the warning distance, less than the matcher resolves, and called 84 % of safe
// frames danger in the robustness matrix (scripts/robustness). The same rig at 320x240,
// and the seed rig at 102x76, resolve it and read the floor.

#include <cstdio>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "alerts/arbiter.h"
#include "rendered_stages.h"
#include "tools/scenegen/presets.h"

namespace stepguard {
namespace {

struct Looked {
  double tolerance_px = 0.0;
  bool resolves = false;
  int unresolvable = 0;
  int unknown = 0;
  int danger = 0;
  bool calibration_fault = false;
};

// Twenty frames of a flat floor seen through a rig of baseline_m at width x height.
Looked look_at_floor(double baseline_m, int width, int height) {
  scenegen::Scene scene = scenegen::preset("flat-floor");
  scenegen::set_resolution(scene, 320, 240);
  scene.rig.baseline_m = baseline_m;
  Config config;
  config.rectifier = {width, height};
  testing::RenderedStages rendered(scene, config);
  Arbiter arbiter(config.arbiter);
  Looked out;
  out.tolerance_px = rendered.stages().tolerance_px();
  out.resolves = rendered.stages().resolves_margin();
  for (int i = 0; i < 20; ++i) {
    const HazardReport& report = rendered.look(rendered.renderer().pose_at(0.0, 0.05 * i));
    out.unresolvable += report.calibration.unresolvable;
    out.unknown += report.dropoff.state == DropOffState::kUnknown;
    out.danger += report.dropoff.state == DropOffState::kDanger;
    if (const auto event = arbiter.update(report, report.t_mono_ns)) {
      out.calibration_fault = out.calibration_fault || (event->cue == Cue::kFault &&
                                                        event->fault == FaultKind::kCalibration);
    }
  }
  return out;
}

TEST(MarginResolution, AShortBaselineAtLowResolutionIsUnknownAndToldNotDanger) {
  const Looked short_small = look_at_floor(0.03, 102, 76);
  std::printf("30 mm at 102x76: the margin moves the floor by %.3f px\n", short_small.tolerance_px);
  EXPECT_LT(short_small.tolerance_px, Config{}.dropoff.min_resolvable_px);
  EXPECT_FALSE(short_small.resolves);
  EXPECT_EQ(short_small.unresolvable, 20);
  EXPECT_EQ(short_small.unknown, 20);
  EXPECT_EQ(short_small.danger, 0);
  EXPECT_TRUE(short_small.calibration_fault);
}

TEST(MarginResolution, TheSameRigAtTheServicesSizeAndTheSeedRigSmallReadTheFloor) {
  for (const auto& [baseline_m, width, height] :
       {std::tuple{0.03, 320, 240}, std::tuple{0.12, 102, 76}}) {
    SCOPED_TRACE(std::to_string(baseline_m) + " m at " + std::to_string(width));
    const Looked looked = look_at_floor(baseline_m, width, height);
    std::printf("%.0f mm at %dx%d: the margin moves the floor by %.3f px\n", baseline_m * 1000.0,
                width, height, looked.tolerance_px);
    EXPECT_TRUE(looked.resolves);
    EXPECT_EQ(looked.unresolvable, 0);
    EXPECT_EQ(looked.danger, 0);
    EXPECT_FALSE(looked.calibration_fault);
    EXPECT_LT(looked.unknown, 20);  // the floor is read, after the check's first looks
  }
}

}  // namespace
}  // namespace stepguard
