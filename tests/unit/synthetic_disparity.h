#pragma once

#include <cmath>
#include <numbers>

#include <opencv2/core.hpp>

#include "pipeline/mount.h"
#include "pipeline/rectified_geometry.h"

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

}  // namespace stepguard::testing
