#pragma once

#include <string>
#include <vector>

#include "config/config.h"
#include "pipeline/geometry/row_offset_model.h"
#include "pipeline/geometry/stereo_calibration.h"

namespace stepguard {

// What `stepguard calibrate check` reads.
struct CalibrationCheckRequest {
  std::vector<std::string> recordings;  // EuRoC recordings (labelled ones, with --faults)
  std::string calibration;              // stereo calibration file (default: the config's)
  int max_frames = 0;                   // frames to check (0: all)
  bool faults = false;                  // the table of calibrations made wrong on purpose
};

// A calibration made wrong by a known amount, as a rig drifts: the right camera's principal
// point moved down (a vertical offset), the rig's rotation about its baseline, or the right
// focal length, in the calibration file the service is given.
struct CalibrationDrift {
  enum class Kind { kNone, kVerticalOffset, kBaselineRotation, kFocalMismatch };
  Kind kind = Kind::kNone;
  double amount = 0.0;  // px, degrees, or share
  std::string name() const;
};

// The faults of the table (issue 25): offsets of 0.25 to 3 px, rotations of 0.1 to
// 1 degree about the baseline, focal mismatches of 0.5 to 2 %, and the calibration as it is.
std::vector<CalibrationDrift> calibration_drift_cases();

// `calibration` made wrong by `fault`.
StereoCalibration apply_drift(const StereoCalibration& calibration, const CalibrationDrift& fault);

// The rows' misalignment the service's rectification gives when a rig whose true calibration
// is `truth` (an ideal rectified one: a rendered walk's) is rectified with `used`: where each
// point of the rectified left view lands on the rectified right one, fitted as a
// RowOffsetModel about the rectified principal point (camera pixels). The disparity of each
// point is its floor's at `mount`.
RowOffsetModel true_row_offsets(const StereoCalibration& truth, const StereoCalibration& used,
                                const Mount& mount);

// `stepguard calibrate check`: the online check's figures over a recording, look by look,
// then its verdict; with --faults, the table of calibration faults on labelled recordings.
// Returns the exit status (1 when a fault case misses the bar).
int run_calibrate_check(const Config& config, const CalibrationCheckRequest& request);

}  // namespace stepguard
