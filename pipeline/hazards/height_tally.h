#pragma once

#include <cstdint>

namespace stepguard {

// How one image row's disparities become heights below the camera for Algorithm 1
// (descending-stairs-low-power-stereo.txt eqs. 1-6 folded into two terms per row):
// height(u) = (coefficient16 + slope16 u) / d16(u) + offset_m, for d16(u) >= min_d16.
struct RowHeightParams {
  float coefficient16 = 0.0F;  // the row's term, times 16 (d16 is in 1/16 px)
  float slope16 = 0.0F;        // the per-column term, times 16
  float offset_m = 0.0F;       // added to every height
  float inverse_bin = 100.0F;  // histogram bins per metre
  float t_g_m = 0.82F;         // deeper than this is below the floor
  int min_d16 = 1;             // smaller disparities carry no depth
  int last_bin = 0;            // deeper heights share this bin
};

// What a row adds to its band.
struct RowTally {
  std::uint32_t valid = 0;      // pixels with depth
  std::uint32_t below = 0;      // of them, deeper than t_g_m
  std::int64_t column_sum = 0;  // sum of the columns of those below
};

// Tallies columns [u_first, u_end) of a CV_16S disparity row and, unless counts is nullptr,
// adds each valid pixel to counts[bin], bin = clamp(int(height inverse_bin), 0, last_bin).
// counts has last_bin + 2 entries: the last takes the pixels without depth, so the vector
// loop never branches.
// Vectorised with OpenCV's universal intrinsics where the build has SIMD; the same float
// operations in the same order as the scalar tail, so every pixel gets the same bin.
RowTally tally_row_heights(const std::int16_t* row, int u_first, int u_end,
                           const RowHeightParams& params, std::uint32_t* counts);

}  // namespace stepguard
