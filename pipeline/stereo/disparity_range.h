#pragma once

namespace stepguard {

// The disparity search a matcher runs at one working resolution, derived from
// MatcherParams and the rectified geometry.
struct DisparityRange {
  int min_disparity_px = 0;
  int num_disparities = 16;  // a multiple of 16, as StereoBM requires
  int block_size_px = 9;

  int max_disparity_px() const { return min_disparity_px + num_disparities - 1; }
};

}  // namespace stepguard
