#pragma once

namespace stepguard {

// Which block matcher computes disparity.
enum class MatcherEngine {
  kOpenCvBm,    // OpenCV's StereoBM over the whole depth range
  kGuidedBm,    // stepguard's SAD matcher over the band the tracked floor predicts
  kOpenCvSgbm,  // OpenCV's semi-global matcher over the whole range: a reference, not for
                // the board (several times StereoBM's cost, and it allocates per frame)
};

// SAD block matching (Konolige's matcher). The disparity search range follows from
// geometry rather than being set in pixels, so it stays right at every working
// resolution: d_max = f*T/min_depth_m, d_min = f*T/max_depth_m (eq. 1). The guided engine
// searches, row by row, only from band_drop_m below the predicted floor to band_rise_m
// above it; a hazard stands on the floor, so its foot is inside the band, and whatever
// lies beyond it (a wall, a stairwell) is reported from a whole-range pass at a quarter
// of the size (pipeline/stereo/coarse_guard.h).
struct MatcherParams {
  MatcherEngine engine = MatcherEngine::kGuidedBm;
  int block_size_px = 0;     // odd SAD window at the working resolution; 0 = auto
  double min_depth_m = 0.8;  // nearest depth searched (sets the largest disparity)
  double max_depth_m = 5.0;  // farthest depth searched (sets the smallest disparity)
  // Percent margin of the best SAD over the second best. 15, as OpenCV's stereo sample:
  // on the real Middlebury pairs it cuts the bad-2px rate by 15 to 34 % (cloth3 0.0185 to
  // 0.0122, teddy 0.092 to 0.079) for 1 to 2 points of density, and on the stair carpet's
  // real texture at 102x76 its false dangers from 2.0 % to 0.5 % (docs/robustness.md); 10
  // let the faint texture's ambiguous matches through as drops. It costs nothing per pixel.
  int uniqueness_ratio = 15;
  int texture_threshold = 10;  // minimum summed prefiltered texture in the window
  int prefilter_cap = 31;      // clip of the x-Sobel prefilter
  int speckle_window_px = 0;   // speckle filter window (0 disables)
  int speckle_range_px = 2;    // allowed disparity variation inside a speckle
  int lr_max_diff_px = -1;     // guided: left-right consistency tolerance; -1 disables
  double band_drop_m = 0.3;    // guided: deepest point below the predicted floor searched
  // guided: tallest point above the predicted floor searched. Obstacles need it: above the
  // band only the quarter-size guard sees them, too coarsely for a pole or a distance
  // within 5 %, and its far misses read as obstacles on a flat floor (ObstacleScene).
  double band_rise_m = 0.50;
  // guided: where the quarter-size pass sees points deeper than a row's band (a flight
  // down, a drop-off), that row's band is widened down to them before the fine search, so
  // the treads below are matched at full precision, not the guard's quarter precision.
  bool band_follow_drops = true;
};

}  // namespace stepguard
