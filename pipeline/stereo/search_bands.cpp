#include "pipeline/stereo/search_bands.h"

#include <algorithm>
#include <cmath>

#include "pipeline/stereo/disparity_range.h"

namespace stepguard {

void SearchBands::set_full(const DisparityRange& range, int rows) {
  const auto first = static_cast<std::int16_t>(range.min_disparity_px);
  const auto last = static_cast<std::int16_t>(range.min_disparity_px + range.num_disparities - 1);
  lo.assign(static_cast<std::size_t>(rows), first);
  hi.assign(static_cast<std::size_t>(rows), last);
}

void floor_search_bands(const DisparityPlane& floor, const FloorBandParams& params,
                        const DisparityRange& range, int u_first, int u_last, SearchBands& bands) {
  const int rows = static_cast<int>(bands.lo.size());
  const int first = range.min_disparity_px;
  const int last = range.min_disparity_px + range.num_disparities - 1;
  const double height = params.camera_height_m;
  const double far_scale = height / (height + params.drop_m);
  const bool rise_bounded = params.rise_m < height;
  const double near_scale = rise_bounded ? height / (height - params.rise_m) : 0.0;
  for (int v = 0; v < rows; ++v) {
    const double d_a = floor.at(u_first, v);
    const double d_b = floor.at(u_last, v);
    const double d_min = std::min(d_a, d_b);
    const double d_max = std::max(d_a, d_b);
    int lo = first;
    int hi = last;
    if (d_max > 0.0) {
      if (d_min > 0.0) {
        lo = static_cast<int>(std::floor(d_min * far_scale)) - 1;
      }
      if (rise_bounded) {
        hi = static_cast<int>(std::ceil(d_max * near_scale)) + 1;
      }
    }
    lo = std::clamp(lo, first, last);
    hi = std::clamp(hi, first, last);
    // Three disparities at least, so that an inner best has neighbours to interpolate.
    if (hi - lo < 2) {
      hi = std::min(last, lo + 2);
      lo = std::max(first, hi - 2);
    }
    const auto index = static_cast<std::size_t>(v);
    bands.lo[index] = static_cast<std::int16_t>(lo);
    bands.hi[index] = static_cast<std::int16_t>(hi);
  }
}

double searched_share(const SearchBands& bands, const DisparityRange& range) {
  if (bands.lo.empty()) {
    return 0.0;
  }
  // As the matcher searches them: clamped to the range.
  const int first = range.min_disparity_px;
  const int last = range.max_disparity_px();
  double searched = 0.0;
  for (std::size_t v = 0; v < bands.lo.size(); ++v) {
    const int lo = std::clamp(static_cast<int>(bands.lo[v]), first, last);
    const int hi = std::clamp(static_cast<int>(bands.hi[v]), lo, last);
    searched += hi - lo + 1;
  }
  return searched / (static_cast<double>(bands.lo.size()) * range.num_disparities);
}

}  // namespace stepguard
