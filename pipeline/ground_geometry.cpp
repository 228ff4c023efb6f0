#include "pipeline/ground_geometry.h"

#include <cmath>
#include <limits>
#include <numbers>

namespace stepguard {

namespace {

double radians(double degrees) {
  return degrees * std::numbers::pi / 180.0;
}

}  // namespace

double depth_from_disparity(double disparity_px, double focal_px, double baseline_m) {
  if (disparity_px <= 0.0) {
    return 0.0;
  }
  return focal_px * baseline_m / disparity_px;
}

GroundPoint ground_point(double u_px, double v_px, double depth_m,
                         const RectifiedGeometry& geometry, const Mount& mount) {
  const double theta = radians(mount.tilt_deg);
  const double x = (u_px - geometry.cx_px) / geometry.fx_px * depth_m;
  const double y = (v_px - geometry.cy_px) / geometry.fy_px * depth_m;
  GroundPoint point;
  point.below_camera_m = y * std::cos(theta) + depth_m * std::sin(theta);
  point.forward_m = depth_m * std::cos(theta) - y * std::sin(theta);
  point.lateral_m = x;
  return point;
}

double floor_distance_for_row(double v_px, const RectifiedGeometry& geometry, const Mount& mount) {
  // Angle of the row's ray below the horizontal.
  const double angle =
      radians(mount.tilt_deg) + std::atan((v_px - geometry.cy_px) / geometry.fy_px);
  if (angle <= 0.0) {
    return std::numeric_limits<double>::infinity();
  }
  if (angle >= std::numbers::pi / 2.0) {
    return 0.0;  // straight down or behind: the floor under the camera
  }
  return mount.camera_height_m / std::tan(angle);
}

double row_for_floor_distance(double forward_m, const RectifiedGeometry& geometry,
                              const Mount& mount) {
  const double angle = std::atan2(mount.camera_height_m, forward_m);
  return geometry.cy_px + geometry.fy_px * std::tan(angle - radians(mount.tilt_deg));
}

}  // namespace stepguard
