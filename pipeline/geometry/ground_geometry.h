#pragma once

#include <optional>

#include <opencv2/core.hpp>

#include "pipeline/geometry/mount.h"
#include "pipeline/geometry/rectified_geometry.h"

namespace stepguard {

// A point seen by the left camera, in the frame of the floor under the user: how far it
// lies below the camera along the floor's normal, how far ahead of the camera along the
// floor, and to the side.
struct GroundPoint {
  double below_camera_m = 0.0;  // the paper's "rectified depth": height below the camera
  double forward_m = 0.0;       // horizontal distance ahead of the camera
  double lateral_m = 0.0;       // to the right of the camera, positive right
};

// The ground disparity plane d = a u + b v + c over the image, in pixels at the geometry's
// size (robotic-sensing-partially-sighted.txt, eq. 2). Every plane in front of the camera
// maps to such a plane of disparity, the floor among them.
struct DisparityPlane {
  double a = 0.0;  // px of disparity per column
  double b = 0.0;  // px of disparity per row
  double c = 0.0;  // px of disparity at (0, 0)

  double at(double u_px, double v_px) const { return a * u_px + b * v_px + c; }
};

// Eq. 1: Z = f * T / d. Returns 0 for a non-positive disparity (no depth).
double depth_from_disparity(double disparity_px, double focal_px, double baseline_m);

// The floor's downward unit normal in camera coordinates (x right, y down, z along the
// optical axis): (sin(roll) cos(tilt), cos(roll) cos(tilt), sin(tilt)).
cv::Vec3d floor_down(const Mount& mount);

// How fast a camera turning at omega (rad/s, in its own axes, as a gyroscope measures)
// changes its mount's tilt and roll, in deg/s. The floor's down direction is fixed in the
// world, so in the turning camera's axes it moves as d' = -omega x d; differentiating
// tilt = asin(d_z) and roll = atan2(d_x, d_y) gives the rates. Looking straight down
// (cos(tilt) = 0) roll is undefined and both rates are 0.
struct AttitudeRates {
  double tilt_dps = 0.0;
  double roll_dps = 0.0;
};
AttitudeRates attitude_rates(const Mount& mount, const cv::Vec3d& omega_rad_s);

// Undoes the camera's pose for pixel (u, v) at depth Z along the optical axis: the inverse
// of the seed paper's eqs. 2-6 (a rotation by the tilt, then projection P), with the roll
// about the optical axis added. With zero roll, a point at camera coordinates (X, Y, Z)
// lies Y cos(theta) + Z sin(theta) below the camera and Z cos(theta) - Y sin(theta) ahead.
GroundPoint ground_point(double u_px, double v_px, double depth_m,
                         const RectifiedGeometry& geometry, const Mount& mount);

// Horizontal distance at which the ray through image row v (at the centre column) meets
// the floor camera_height_m below the camera. Returns +infinity for rows at or above the
// horizon, 0 for rays meeting the floor behind the camera's foot point.
double floor_distance_for_row(double v_px, const RectifiedGeometry& geometry, const Mount& mount);

// The image row (possibly fractional, possibly outside the image) whose centre-column ray
// meets the floor at forward_m: the inverse of floor_distance_for_row.
double row_for_floor_distance(double forward_m, const RectifiedGeometry& geometry,
                              const Mount& mount);

// The disparity plane of the floor seen from a mount. With n the floor's normal and h the
// camera height, a pixel's ray r meets the floor at Z = h / (n . r), so
// d = f T (n . r) / h, which is linear in (u, v).
DisparityPlane floor_disparity_plane(const Mount& mount, const RectifiedGeometry& geometry);

// The mount that sees a disparity plane as its floor: the inverse of
// floor_disparity_plane. Empty when the plane lies behind or above the camera (no
// positive-depth floor below it).
std::optional<Mount> mount_from_disparity_plane(const DisparityPlane& plane,
                                                const RectifiedGeometry& geometry);

}  // namespace stepguard
