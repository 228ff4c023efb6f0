#pragma once

#include <optional>
#include <string>

#include "pipeline/geometry/stereo_calibration.h"

namespace stepguard {

// The part of a stereo calibration a fault is in, for a loader to name in its own file's
// terms (EuRoC's intrinsics and T_BS, or the K1, D1, ..., R, T of a calibration file).
enum class CalibrationPart { kImageSize, kLeftK, kLeftD, kRightK, kRightD, kR, kT };

// What is wrong with a stereo calibration: the part, and why, in words.
struct CalibrationFault {
  CalibrationPart part = CalibrationPart::kImageSize;
  std::string what;
};

// The ranges a calibration's numbers must lie in before they enter geometry.
struct CalibrationLimits {
  int max_side_px = 4096;  // image width and height: the rectifier's maps take 6 bytes a pixel
  double max_focal_over_width = 100.0;  // fx/width and fy/height: a 0.6 degree field of view
  double max_distortion = 1e4;          // |coefficient|, rational-model terms included
  double rotation_tolerance = 1e-6;     // |R^T R - I| and |det R - 1|
  double min_baseline_m = 0.01;
  double max_baseline_m = 1.0;  // wider than any walking aid: a calibration in other units
};

// The first fault of a calibration, or nothing when every number is finite and in range:
// a positive image size; K of the form [fx 0 cx; 0 fy cy; 0 0 1] with positive focal
// lengths and the principal point inside the image; finite distortion; R a rotation
// (orthonormal, determinant +1); T finite, its length a baseline. A NaN anywhere would
// otherwise pass every comparison that guards the pipeline (a NaN cx makes no floor, and
// every frame safe), so each value is checked for what it must be, never for what it must
// not be.
std::optional<CalibrationFault> check_stereo_calibration(const StereoCalibration& calibration,
                                                         const CalibrationLimits& limits = {});

// The fault of a rotation alone (orthonormal with determinant +1, to the tolerance), or
// nothing: for the loaders' checks of each sensor's pose.
std::optional<std::string> check_rotation(const cv::Matx33d& R, double tolerance = 1e-6);

}  // namespace stepguard
