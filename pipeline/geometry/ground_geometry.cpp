#include "pipeline/geometry/ground_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace stepguard {

namespace {

double radians(double degrees) {
  return degrees * std::numbers::pi / 180.0;
}

double degrees(double radians) {
  return radians * 180.0 / std::numbers::pi;
}

// The horizontal direction the camera looks along: the optical axis with its component
// along the floor normal removed. Its length is cos(tilt).
cv::Vec3d forward_unnormalised(const cv::Vec3d& down) {
  return cv::Vec3d(0.0, 0.0, 1.0) - down[2] * down;
}

}  // namespace

double depth_from_disparity(double disparity_px, double focal_px, double baseline_m) {
  if (disparity_px <= 0.0) {
    return 0.0;
  }
  return focal_px * baseline_m / disparity_px;
}

cv::Vec3d floor_down(const Mount& mount) {
  const double tilt = radians(mount.tilt_deg);
  const double roll = radians(mount.roll_deg);
  return {std::sin(roll) * std::cos(tilt), std::cos(roll) * std::cos(tilt), std::sin(tilt)};
}

AttitudeRates attitude_rates(const Mount& mount, const cv::Vec3d& omega_rad_s) {
  const cv::Vec3d d = floor_down(mount);
  const cv::Vec3d d_dot = -omega_rad_s.cross(d);
  const double horizontal_sq = d[0] * d[0] + d[1] * d[1];  // cos^2(tilt)
  if (horizontal_sq < 1e-12) {
    return {};
  }
  return {degrees(d_dot[2] / std::sqrt(horizontal_sq)),
          degrees((d[1] * d_dot[0] - d[0] * d_dot[1]) / horizontal_sq)};
}

GroundPoint ground_point(double u_px, double v_px, double depth_m,
                         const RectifiedGeometry& geometry, const Mount& mount) {
  const cv::Vec3d down = floor_down(mount);
  const cv::Vec3d point((u_px - geometry.cx_px) / geometry.fx_px * depth_m,
                        (v_px - geometry.cy_px) / geometry.fy_px * depth_m, depth_m);
  const cv::Vec3d forward = cv::normalize(forward_unnormalised(down));
  GroundPoint ground;
  ground.below_camera_m = point.dot(down);
  ground.forward_m = point.dot(forward);
  ground.lateral_m = point.dot(down.cross(forward));
  return ground;
}

double floor_distance_for_row(double v_px, const RectifiedGeometry& geometry, const Mount& mount) {
  const cv::Vec3d down = floor_down(mount);
  const cv::Vec3d ray(0.0, (v_px - geometry.cy_px) / geometry.fy_px, 1.0);
  const double n_r = ray.dot(down);
  if (n_r <= 0.0) {
    return std::numeric_limits<double>::infinity();
  }
  const double cos_tilt = std::cos(radians(mount.tilt_deg));
  // forward = Z (f . r) with f = (z - sin(tilt) n) / cos(tilt) and Z = h / (n . r).
  const double forward = (mount.camera_height_m / n_r - mount.camera_height_m * down[2]) / cos_tilt;
  return std::max(0.0, forward);
}

double row_for_floor_distance(double forward_m, const RectifiedGeometry& geometry,
                              const Mount& mount) {
  const cv::Vec3d down = floor_down(mount);
  const double cos_tilt = std::cos(radians(mount.tilt_deg));
  // Solve floor_distance_for_row for the row: n . r = h / (D cos(tilt) + h sin(tilt)).
  const double n_r =
      mount.camera_height_m / (forward_m * cos_tilt + mount.camera_height_m * down[2]);
  return geometry.cy_px + geometry.fy_px * (n_r - down[2]) / down[1];
}

DisparityPlane floor_disparity_plane(const Mount& mount, const RectifiedGeometry& geometry) {
  const cv::Vec3d down = floor_down(mount);
  const double f_t = geometry.fx_px * geometry.baseline_m;
  const double h = mount.camera_height_m;
  DisparityPlane plane;
  plane.a = f_t * down[0] / (geometry.fx_px * h);
  plane.b = f_t * down[1] / (geometry.fy_px * h);
  plane.c = f_t * down[2] / h - plane.a * geometry.cx_px - plane.b * geometry.cy_px;
  return plane;
}

std::optional<Mount> mount_from_disparity_plane(const DisparityPlane& plane,
                                                const RectifiedGeometry& geometry) {
  const double f_t = geometry.fx_px * geometry.baseline_m;
  // n / h, from d = f T (n . r) / h.
  const cv::Vec3d n_over_h(plane.a * geometry.fx_px / f_t, plane.b * geometry.fy_px / f_t,
                           (plane.c + plane.a * geometry.cx_px + plane.b * geometry.cy_px) / f_t);
  const double norm = cv::norm(n_over_h);
  // A floor below the camera has its normal pointing down the image (n_y > 0); anything
  // else is a wall or a ceiling seen as a plane.
  if (!(norm > 0.0) || !std::isfinite(norm) || n_over_h[1] <= 0.0) {
    return std::nullopt;
  }
  const cv::Vec3d down = n_over_h / norm;
  Mount mount;
  mount.camera_height_m = 1.0 / norm;
  mount.tilt_deg = degrees(std::asin(std::clamp(down[2], -1.0, 1.0)));
  mount.roll_deg = degrees(std::atan2(down[0], down[1]));
  return mount;
}

}  // namespace stepguard
