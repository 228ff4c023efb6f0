#pragma once

#include <cstdint>
#include <vector>

#include "pipeline/geometry/ground_geometry.h"

namespace stepguard {

struct DisparityRange;

// The disparities a block matcher searches, row by row, inclusive, in whole pixels at the
// working resolution. A matcher reports a best match on a band's edge at that edge: the
// point lies at least that far beyond it.
struct SearchBands {
  std::vector<std::int16_t> lo;  // per row: smallest disparity searched
  std::vector<std::int16_t> hi;  // per row: largest disparity searched

  // Every row searches the whole range.
  void set_full(const DisparityRange& range, int rows);
};

// What the ground predicts about the disparity a hazard can have.
struct FloorBandParams {
  double camera_height_m = 0.78;  // the predicted floor's distance below the camera
  double drop_m = 0.5;            // deepest point below the floor searched
  double rise_m = 0.3;            // tallest point above the floor searched
};

// Ground-guided search (issue 9): on the ray through a pixel, a point h below the camera
// has disparity d = f T (n . r) / h, so with the floor's disparity d_f (the plane d = au +
// bv + c, robotic-sensing-partially-sighted.txt eq. 2) at height H, a point drop_m below
// the floor has d_f H / (H + drop_m) and one rise_m above it d_f H / (H - rise_m). A row's
// band is that interval over the columns [u_first, u_last], widened by a pixel each side
// for the sub-pixel fit and clamped to the range. Rows at or above the horizon search the
// whole range.
void floor_search_bands(const DisparityPlane& floor, const FloorBandParams& params,
                        const DisparityRange& range, int u_first, int u_last, SearchBands& bands);

// The share of rows x disparities of the whole range the bands search.
double searched_share(const SearchBands& bands, const DisparityRange& range);

}  // namespace stepguard
