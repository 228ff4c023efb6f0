#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace stepguard {

// One camera of OpenCV's pinhole model: K and the distortion coefficients in OpenCV's
// order (k1, k2, p1, p2[, k3[, k4, k5, k6[, s1..s4[, tx, ty]]]]: 4, 5, 8, 12 or 14 of
// them, so rational-model calibrations keep every term), at the recorded resolution.
struct CameraModel {
  cv::Matx33d K = cv::Matx33d::eye();
  std::vector<double> D = std::vector<double>(5, 0.0);
};

// A calibrated stereo pair in OpenCV's convention: a point X0 in the left (cam0) frame is
// X1 = R * X0 + T in the right (cam1) frame, T in metres.
struct StereoCalibration {
  CameraModel left;
  CameraModel right;
  cv::Matx33d R = cv::Matx33d::eye();
  cv::Vec3d T = cv::Vec3d(-0.12, 0.0, 0.0);
  cv::Size image_size;
};

}  // namespace stepguard
