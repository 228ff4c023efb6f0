#pragma once

namespace stepguard {

// SAD block matching (Konolige's matcher, OpenCV StereoBM). The disparity search range
// follows from geometry rather than being set in pixels, so it stays right at every
// working resolution: d_max = f*T/min_depth_m, d_min = f*T/max_depth_m (eq. 1).
struct MatcherParams {
  int block_size_px = 0;       // odd SAD window at the working resolution; 0 = auto
  double min_depth_m = 0.8;    // nearest depth searched (sets the largest disparity)
  double max_depth_m = 5.0;    // farthest depth searched (sets the smallest disparity)
  int uniqueness_ratio = 10;   // percent margin of the best SAD over the second best
  int texture_threshold = 10;  // minimum summed prefiltered texture in the window
  int prefilter_cap = 31;      // clip of the x-Sobel prefilter
  int speckle_window_px = 0;   // speckle filter window (0 disables)
  int speckle_range_px = 2;    // allowed disparity variation inside a speckle
};

}  // namespace stepguard
