#pragma once

#include "pipeline/geometry/mount.h"
#include "pipeline/geometry/rectified_geometry.h"

namespace stepguard {

// How large a disparity error the drop-off classifier tolerates, in pixels of `geometry`.
// A height below the camera comes from depth, Z = f T / d (descending-stairs eq. 1): a
// floor point h below the camera read with disparity d + e lies at h d / (d + e), so an
// error e moves it by about h e / d. The classifier calls a point below the floor once it
// lies more than the margin (T_G - camera height) deeper, so a systematic error up to
//     e_max = d_far * margin_m / h
// cannot raise a drop-off, where d_far is the floor's disparity at the far end of the
// bands (the smallest disparity the classifier reads). The same bound holds for rows out
// of line: on an edge at 45 degrees a row offset moves the match along the row one for
// one. Returns 0 when the far distance lies beyond the horizon.
double disparity_tolerance_px(const RectifiedGeometry& geometry, const Mount& mount,
                              double far_distance_m, double margin_m);

}  // namespace stepguard
