#pragma once

#include "pipeline/mount.h"
#include "pipeline/rectified_geometry.h"

namespace stepguard {

// A point seen by the left camera, in the frame of the camera's horizontal plane: how far
// it lies below that plane, how far ahead of the camera along the floor, and to the side.
struct GroundPoint {
  double below_camera_m = 0.0;  // the paper's "rectified depth": height below the camera
  double forward_m = 0.0;       // horizontal distance ahead of the camera
  double lateral_m = 0.0;       // to the right of the camera, positive right
};

// Eq. 1: Z = f * T / d. Returns 0 for a non-positive disparity (no depth).
double depth_from_disparity(double disparity_px, double focal_px, double baseline_m);

// Undoes the camera tilt for pixel (u, v) at depth Z along the optical axis: the inverse
// of the paper's eqs. 2-6 (rotation about the X axis by the tilt, then projection P).
// With y pointing down in the image, a point at camera coordinates (X, Y, Z) lies
// Y cos(theta) + Z sin(theta) below the camera's horizontal plane and
// Z cos(theta) - Y sin(theta) ahead of it.
GroundPoint ground_point(double u_px, double v_px, double depth_m,
                         const RectifiedGeometry& geometry, const Mount& mount);

// Horizontal distance at which the ray through image row v meets a flat floor
// camera_height_m below the camera; every pixel of a row meets the floor at the same
// forward distance. Returns +infinity for rows at or above the horizon.
double floor_distance_for_row(double v_px, const RectifiedGeometry& geometry, const Mount& mount);

// The image row (possibly fractional, possibly outside the image) whose ray meets the flat
// floor at forward_m: the inverse of floor_distance_for_row.
double row_for_floor_distance(double forward_m, const RectifiedGeometry& geometry,
                              const Mount& mount);

}  // namespace stepguard
