#include "pipeline/geometry/calibration_check.h"

#include <cmath>
#include <sstream>

namespace stepguard {

namespace {

std::string text(double v) {
  if (std::isnan(v)) {
    return "nan";  // whatever its sign bit: "-nan" reads as a number
  }
  std::ostringstream out;
  out.precision(9);
  out << v;
  return out.str();
}

// Finite and within [low, high]: false for NaN, which fails every comparison.
bool within(double v, double low, double high) {
  return std::isfinite(v) && v >= low && v <= high;
}

std::optional<std::string> check_camera(const cv::Matx33d& K, cv::Size size,
                                        const CalibrationLimits& limits) {
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(K.val[i])) {
      return "K(" + std::to_string(i / 3) + "," + std::to_string(i % 3) + ") is " + text(K.val[i]) +
             ", not a finite number";
    }
  }
  if (K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0) {
    return "K is not a camera matrix [fx s cx; 0 fy cy; 0 0 1]";
  }
  if (!within(K(0, 0), 1e-9, limits.max_focal_over_width * size.width)) {
    return "fx " + text(K(0, 0)) + " px is not in (0, " +
           text(limits.max_focal_over_width * size.width) + "]";
  }
  if (!within(K(1, 1), 1e-9, limits.max_focal_over_width * size.height)) {
    return "fy " + text(K(1, 1)) + " px is not in (0, " +
           text(limits.max_focal_over_width * size.height) + "]";
  }
  if (!within(K(0, 2), 0.0, size.width)) {
    return "cx " + text(K(0, 2)) + " px is outside the image's width [0, " +
           std::to_string(size.width) + "]";
  }
  if (!within(K(1, 2), 0.0, size.height)) {
    return "cy " + text(K(1, 2)) + " px is outside the image's height [0, " +
           std::to_string(size.height) + "]";
  }
  if (!within(std::abs(K(0, 1)), 0.0, K(0, 0))) {
    return "the skew " + text(K(0, 1)) + " is not a number below fx";
  }
  return std::nullopt;
}

std::optional<std::string> check_distortion(const std::vector<double>& D,
                                            const CalibrationLimits& limits) {
  const std::size_t n = D.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    return std::to_string(n) + " coefficients, not 4, 5, 8, 12 or 14";
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!within(std::abs(D[i]), 0.0, limits.max_distortion)) {
      return "coefficient " + std::to_string(i) + " is " + text(D[i]) +
             ", not a finite number of magnitude at most " + text(limits.max_distortion);
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> check_rotation(const cv::Matx33d& R, double tolerance) {
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(R.val[i])) {
      return "R(" + std::to_string(i / 3) + "," + std::to_string(i % 3) + ") is " + text(R.val[i]) +
             ", not a finite number";
    }
  }
  const double orthonormal = cv::norm(R.t() * R - cv::Matx33d::eye(), cv::NORM_INF);
  if (!(orthonormal <= tolerance)) {
    return "not a rotation: R^T R differs from the identity by " + text(orthonormal);
  }
  const double det = cv::determinant(R);
  if (!(std::abs(det - 1.0) <= tolerance)) {
    return "not a rotation: its determinant is " + text(det) +
           (det < 0.0 ? " (a reflection: are two axes swapped?)" : "");
  }
  return std::nullopt;
}

std::optional<CalibrationFault> check_stereo_calibration(const StereoCalibration& c,
                                                         const CalibrationLimits& limits) {
  const cv::Size size = c.image_size;
  if (size.width <= 0 || size.height <= 0 || size.width > limits.max_side_px ||
      size.height > limits.max_side_px) {
    return CalibrationFault{CalibrationPart::kImageSize,
                            std::to_string(size.width) + "x" + std::to_string(size.height) +
                                " is not an image size of 1 to " +
                                std::to_string(limits.max_side_px) + " px a side"};
  }
  if (auto why = check_camera(c.left.K, size, limits)) {
    return CalibrationFault{CalibrationPart::kLeftK, *why};
  }
  if (auto why = check_distortion(c.left.D, limits)) {
    return CalibrationFault{CalibrationPart::kLeftD, *why};
  }
  if (auto why = check_camera(c.right.K, size, limits)) {
    return CalibrationFault{CalibrationPart::kRightK, *why};
  }
  if (auto why = check_distortion(c.right.D, limits)) {
    return CalibrationFault{CalibrationPart::kRightD, *why};
  }
  if (auto why = check_rotation(c.R, limits.rotation_tolerance)) {
    return CalibrationFault{CalibrationPart::kR, *why};
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(c.T[i])) {
      return CalibrationFault{CalibrationPart::kT, "T(" + std::to_string(i) + ") is " +
                                                       text(c.T[i]) + ", not a finite number"};
    }
  }
  const double baseline_m = cv::norm(c.T);
  if (!within(baseline_m, limits.min_baseline_m, limits.max_baseline_m)) {
    return CalibrationFault{CalibrationPart::kT, "the baseline " + text(baseline_m) +
                                                     " m is not in [" +
                                                     text(limits.min_baseline_m) + ", " +
                                                     text(limits.max_baseline_m) + "] m"};
  }
  return std::nullopt;
}

}  // namespace stepguard
