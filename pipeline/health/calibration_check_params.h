#pragma once

namespace stepguard {

// The online calibration check (pipeline/health/calibration_monitor.h): how often it looks,
// how much of the rows' misalignment it may correct, and what it tolerates.
struct CalibrationCheckParams {
  bool enabled = true;
  double interval_s = 1.0;         // one frame checked this often, once warmed up
  int warmup_frames = 5;           // the first frames are all checked, to decide early
  double window_s = 10.0;          // samples older than this are forgotten
  bool correct = true;             // apply the measured row offset in rectification
  double max_correction_px = 2.5;  // larger offsets are told, not corrected (camera px)
  int min_samples = 40;            // samples needed before the check decides anything
  double floor_bias_share = 1.0;   // share of the margins' tolerance a floor bias may use
};

}  // namespace stepguard
