#pragma once

#include <opencv2/core.hpp>

namespace stepguard {

// The ideal pinhole stereo pair that rectification produces, at the working resolution:
// both images share fx, fy, cx, cy, and rows are epipolar lines. Depth follows from
// disparity as Z = fx * T / d (descending-stairs-low-power-stereo.txt, eq. 1).
struct RectifiedGeometry {
  cv::Size size;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  double baseline_m = 0.0;
  // The turn from the left camera's own axes to the rectified left's (stereoRectify's R1):
  // an IMU's rates, given in the camera's axes, are turned by it before ground tracking.
  cv::Matx33d rectified_from_camera = cv::Matx33d::eye();
};

}  // namespace stepguard
