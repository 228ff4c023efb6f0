// A rendered walk over a flat floor seen through a calibration made wrong by a known amount
// (issue 25): the online check measures the rows' offset the wrong calibration gives, corrects
// a small one so the floor reads safe again, and tells a large one as a fault, the frames
// unknown. Also the calibration faults themselves, against the truth computed from the maps,
// and the kept correction's file.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "daemon/service.h"
#include "daemon/tools/calibration_check.h"
#include "drivers/row_correction_file.h"
#include "pipeline/runtime/stereo_stages.h"
#include "rig_calibration.h"
#include "tools/scenegen/presets.h"
#include "tools/scenegen/render.h"

namespace stepguard::calibration_drift_test {
namespace {

using Kind = CalibrationDrift::Kind;

struct DriftRun {
  CalibrationHealth health;
  int danger_frames_after_first_second = 0;
  int unknown_frames = 0;
  int frames = 0;
};

// 3 s of walking at 1 m/s on the flat floor, 20 Hz, through `fault`.
DriftRun walk(const CalibrationDrift& fault, const StereoCalibration** used_out = nullptr) {
  const scenegen::Scene scene = scenegen::preset("flat-floor");
  const scenegen::Renderer renderer(scene);
  Config config;
  config.rectifier = {320, 240};
  config.mount.camera_height_m = scene.rig.camera_height_m;
  config.mount.tilt_deg = scene.rig.tilt_deg;
  static StereoCalibration used;
  used = apply_drift(testing::rig_calibration(scene.rig), fault);
  if (used_out != nullptr) {
    *used_out = &used;
  }
  StereoStages stages(pipeline_params(config, used));
  StereoFrame frame;
  DisparityFrame disparity;
  HazardReport report;
  DriftRun run;
  for (std::uint64_t i = 0; i < 60; ++i) {
    const scenegen::StereoPair pair =
        renderer.render(renderer.pose_at(0.0, 0.05 * static_cast<double>(i)), i);
    frame.left = pair.left;
    frame.right = pair.right;
    frame.index = i;
    frame.t_ns = frame.t_mono_ns = static_cast<std::int64_t>(i) * 50'000'000;
    stages.match(frame, disparity);
    stages.perceive(disparity, report);
    run.danger_frames_after_first_second +=
        i >= 20 && report.dropoff.state == DropOffState::kDanger ? 1 : 0;
    run.unknown_frames += report.dropoff.state == DropOffState::kUnknown ? 1 : 0;
    ++run.frames;
  }
  run.health = report.calibration;
  return run;
}

TEST(CalibrationDrifts, TheTruthFollowsTheDrift) {
  const scenegen::Scene scene = scenegen::preset("flat-floor");
  const StereoCalibration truth = testing::rig_calibration(scene.rig);
  const Mount mount{scene.rig.camera_height_m, scene.rig.tilt_deg, 0.0};
  const RowOffsetModel none = true_row_offsets(truth, truth, mount);
  EXPECT_LT(none.max_abs_px(truth.image_size), 0.01);
  const RowOffsetModel offset =
      true_row_offsets(truth, apply_drift(truth, {Kind::kVerticalOffset, 1.0}), mount);
  EXPECT_NEAR(std::abs(offset.shift_px), 1.0, 0.05);
  // A rotation about the baseline moves the rows by f tan(angle): 1.75 px at 0.1 degree.
  const RowOffsetModel turned =
      true_row_offsets(truth, apply_drift(truth, {Kind::kBaselineRotation, 0.1}), mount);
  EXPECT_NEAR(std::abs(turned.shift_px), scene.rig.focal_px * std::tan(0.1 * M_PI / 180), 0.1);
  const RowOffsetModel focal =
      true_row_offsets(truth, apply_drift(truth, {Kind::kFocalMismatch, 0.01}), mount);
  EXPECT_NEAR(std::abs(focal.scale), 0.01, 0.002);
}

TEST(CalibrationDrift, ASmallRowOffsetIsMeasuredAndCorrected) {
  const StereoCalibration* used = nullptr;
  const DriftRun run = walk({Kind::kVerticalOffset, 1.0}, &used);
  const scenegen::Scene scene = scenegen::preset("flat-floor");
  const RowOffsetModel truth = true_row_offsets(testing::rig_calibration(scene.rig), *used,
                                                {scene.rig.camera_height_m, scene.rig.tilt_deg});
  EXPECT_EQ(run.health.state, CalibrationState::kCorrected);
  const double true_px = truth.max_abs_px(used->image_size);
  EXPECT_NEAR(run.health.max_offset_px, true_px, std::max(0.1, 0.2 * true_px));
  // The correction follows the measurement once it moves by more than 0.05 px.
  EXPECT_NEAR(run.health.correction.shift_px, run.health.measured.shift_px, 0.05);
  EXPECT_LE(run.danger_frames_after_first_second, 0) << "the corrected floor reads safe";
}

TEST(CalibrationDrift, ALargeRowOffsetIsToldAndItsFramesAreUnknown) {
  const DriftRun run = walk({Kind::kVerticalOffset, 3.0});
  EXPECT_EQ(run.health.state, CalibrationState::kNeedsCheck);
  EXPECT_GT(run.health.max_offset_px, 2.0);
  EXPECT_EQ(run.danger_frames_after_first_second, 0);
  EXPECT_GE(run.unknown_frames, run.frames - 5) << "frames it cannot read are unknown";
}

TEST(CalibrationDrift, TheCalibrationAsItIsIsGood) {
  const DriftRun run = walk({Kind::kNone, 0.0});
  EXPECT_EQ(run.health.state, CalibrationState::kGood);
  EXPECT_LT(run.health.max_offset_px, 0.1);
}

TEST(RowCorrectionFile, KeepsACorrectionForItsOwnCalibrationOnly) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "stepguard_row_correction_test";
  fs::create_directories(dir);
  const std::string path = (dir / "row-correction.yaml").string();
  fs::remove(path);
  const StereoCalibration a = testing::rig_calibration(scenegen::preset("flat-floor").rig);
  const StereoCalibration b = apply_drift(a, {Kind::kVerticalOffset, 0.5});
  EXPECT_NE(calibration_identity(a), calibration_identity(b));
  std::string why;
  EXPECT_FALSE(read_row_correction(path, calibration_identity(a), &why));
  EXPECT_TRUE(why.empty()) << "no file yet is no fault";
  write_row_correction(path, calibration_identity(a), {0.625, 0.001, -0.0002});
  const auto kept = read_row_correction(path, calibration_identity(a), &why);
  ASSERT_TRUE(kept.has_value()) << why;
  EXPECT_EQ(kept->shift_px, 0.625);
  EXPECT_EQ(kept->rotation, 0.001);
  EXPECT_EQ(kept->scale, -0.0002);
  EXPECT_FALSE(read_row_correction(path, calibration_identity(b), &why));
  EXPECT_NE(why.find("another calibration"), std::string::npos) << why;
  std::ofstream(path) << "calibration: \"" << calibration_identity(a) << "\"\nshift_px: [1\n";
  EXPECT_FALSE(read_row_correction(path, calibration_identity(a), &why));
  EXPECT_NE(why.find(path), std::string::npos) << why;
  std::ofstream(path) << "calibration: \"" << calibration_identity(a)
                      << "\"\nshift_px: 400\nrotation: 0\nscale: 0\n";
  EXPECT_FALSE(read_row_correction(path, calibration_identity(a), &why));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stepguard::calibration_drift_test
