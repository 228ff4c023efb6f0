#pragma once

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

namespace stepguard {

// The rows' misalignment over a view, in the calibration's (camera) pixels, about the
// rectified principal point: dy(u, v) = shift_px + rotation * (u - cx) + scale * (v - cy).
// A constant offset (a camera moved up, a rotation about the baseline) is the shift; a
// rotation of one view about its optical axis the rotation (radians); a focal length
// mismatch the scale (its share). The online calibration check (issue 25) measures it.
struct RowOffsetModel {
  double shift_px = 0.0;
  double rotation = 0.0;
  double scale = 0.0;

  double at(double du_px, double dv_px) const {
    return shift_px + rotation * du_px + scale * dv_px;
  }
  // The largest |dy| over a view of this size centred on the principal point: at a corner.
  double max_abs_px(cv::Size size) const {
    const double du = 0.5 * size.width;
    const double dv = 0.5 * size.height;
    return std::max({std::abs(at(-du, -dv)), std::abs(at(du, -dv)), std::abs(at(-du, dv)),
                     std::abs(at(du, dv))});
  }
};

}  // namespace stepguard
