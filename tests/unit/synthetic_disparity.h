#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/mount.h"
#include "pipeline/geometry/rectified_geometry.h"

namespace stepguard::testing {

// The geometry of the seed paper's mount at 320x240 (vertical field of view about 27
// degrees: the floor from 0.62 m to 1.69 m at 0.78 m and 38 degrees).
inline RectifiedGeometry seed_geometry(int width = 320, int height = 240) {
  RectifiedGeometry g;
  g.size = cv::Size(width, height);
  g.fx_px = g.fy_px = 500.0 * width / 320.0;
  g.cx_px = (width - 1) / 2.0;
  g.cy_px = (height - 1) / 2.0;
  g.baseline_m = 0.12;
  return g;
}

// Exact StereoBM-format disparity (1/16 px) of a flat floor that drops by drop_m at
// forward distance edge_m (edge_m < 0: no edge), seen from the mount (its roll included).
// Invalid pixels (rays at or above the horizon) hold invalid16.
inline cv::Mat floor_disparity(const RectifiedGeometry& g, const Mount& mount, double edge_m,
                               double drop_m, short invalid16 = -16) {
  cv::Mat d(g.size, CV_16SC1, cv::Scalar(invalid16));
  const double theta = mount.tilt_deg * std::numbers::pi / 180.0;
  const double phi = mount.roll_deg * std::numbers::pi / 180.0;
  // The camera's axes rolled by phi about the optical axis: the floor normal leans to +x.
  const double nx = std::sin(phi) * std::cos(theta), ny = std::cos(phi) * std::cos(theta),
               nz = std::sin(theta);
  for (int v = 0; v < g.size.height; ++v) {
    for (int u = 0; u < g.size.width; ++u) {
      const double x = (u - g.cx_px) / g.fx_px, y = (v - g.cy_px) / g.fy_px;
      const double down = nx * x + ny * y + nz;  // per unit of depth Z
      if (down <= 0.0) {
        continue;
      }
      // Ahead along the floor: the optical axis less its normal part, over cos(theta).
      const double forward = (1.0 - nz * down) / std::cos(theta);
      double z = mount.camera_height_m / down;
      if (edge_m >= 0.0 && z * forward >= edge_m) {
        z = (mount.camera_height_m + drop_m) / down;
      }
      d.at<short>(v, u) = static_cast<short>(std::lround(g.fx_px * g.baseline_m / z * 16.0));
    }
  }
  return d;
}

// A box standing on the floor, in the floor frame under the camera: forward and to the
// right of the camera's foot point, metres.
struct FloorBox {
  double forward0_m = 0.0, forward1_m = 0.0;
  double lateral0_m = 0.0, lateral1_m = 0.0;  // positive right
  double height_m = 0.0;
};

// Exact disparity (1/16 px) of a flat floor with boxes standing on it, seen from the
// mount: each pixel's ray meets the floor or the nearest box (slab test in the floor
// frame). Rays at or above the horizon that meet no box hold invalid16.
inline cv::Mat floor_with_boxes_disparity(const RectifiedGeometry& g, const Mount& mount,
                                          const std::vector<FloorBox>& boxes,
                                          short invalid16 = -16) {
  cv::Mat d(g.size, CV_16SC1, cv::Scalar(invalid16));
  const double theta = mount.tilt_deg * std::numbers::pi / 180.0;
  const double phi = mount.roll_deg * std::numbers::pi / 180.0;
  const cv::Vec3d n(std::sin(phi) * std::cos(theta), std::cos(phi) * std::cos(theta),
                    std::sin(theta));
  const cv::Vec3d f = cv::normalize(cv::Vec3d(0, 0, 1) - n[2] * n);
  const cv::Vec3d l = n.cross(f);
  for (int v = 0; v < g.size.height; ++v) {
    for (int u = 0; u < g.size.width; ++u) {
      const cv::Vec3d r((u - g.cx_px) / g.fx_px, (v - g.cy_px) / g.fy_px, 1.0);
      // The ray in the floor frame (ahead, right, up) from the camera at height h.
      const double ra = r.dot(f), rl = r.dot(l), ru = -r.dot(n);
      double t = ru < 0.0 ? mount.camera_height_m / -ru : std::numeric_limits<double>::infinity();
      for (const FloorBox& b : boxes) {
        double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
        const auto slab = [&](double origin, double dir, double lo, double hi) {
          if (std::abs(dir) < 1e-12) {
            if (origin < lo || origin > hi)
              t0 = t1 + 1.0;
            return;
          }
          double a = (lo - origin) / dir, c = (hi - origin) / dir;
          if (a > c)
            std::swap(a, c);
          t0 = std::max(t0, a);
          t1 = std::min(t1, c);
        };
        slab(0.0, ra, b.forward0_m, b.forward1_m);
        slab(0.0, rl, b.lateral0_m, b.lateral1_m);
        slab(mount.camera_height_m, ru, 0.0, b.height_m);
        if (t0 <= t1 && t0 > 0.0)
          t = std::min(t, t0);
      }
      if (std::isfinite(t)) {
        d.at<short>(v, u) = static_cast<short>(std::lround(g.fx_px * g.baseline_m / t * 16.0));
      }
    }
  }
  return d;
}

}  // namespace stepguard::testing
