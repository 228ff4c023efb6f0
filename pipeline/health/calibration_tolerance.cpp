#include "pipeline/health/calibration_tolerance.h"

#include "pipeline/geometry/ground_geometry.h"

namespace stepguard {

double disparity_tolerance_px(const RectifiedGeometry& geometry, const Mount& mount,
                              double far_distance_m, double margin_m) {
  const double row = row_for_floor_distance(far_distance_m, geometry, mount);
  const double d_far = floor_disparity_plane(mount, geometry).at(geometry.cx_px, row);
  if (!(d_far > 0.0) || !(mount.camera_height_m > 0.0)) {
    return 0.0;
  }
  return d_far * margin_m / mount.camera_height_m;
}

}  // namespace stepguard
