#pragma once

namespace stepguard {

// Parameters of the staircase detector (staircase-detection-modelling-rgbd.txt, sections
// 4-5). Risers follow Spain's Technical Edification Code as the paper does: 13 to 18.5 cm,
// with a tolerance of 6 cm, so a first step lies 10 to 21.5 cm from the floor.
struct StaircaseParams {
  bool enabled = true;
  int every_n_frames = 2;           // runs on every n-th frame (the drop-off classifier on all)
  int cell_px = 4;                  // side of a grid cell at 240 rows, scaled with the working size
  double max_range_m = 4.0;         // cells further away are too coarse to model
  double horizontal_deg = 12.0;     // a cell whose plane tilts less than this is horizontal
  double vertical_deg = 20.0;       // ... within this of vertical, a wall or a riser
  double level_tolerance_m = 0.04;  // cells and regions this close in height are one level
  double riser_min_m = 0.13;        // H_min of the code
  double riser_max_m = 0.185;       // H_max
  double riser_tolerance_m = 0.06;  // H_tol: levels differ by H_min - H_tol/2 .. H_max + H_tol/2
  double min_step_width_m = 0.50;   // a level narrower than this is not a step (a box top)
  double min_level_area_m2 = 0.015;  // levels smaller than this are noise
  // The image cue (robotic-sensing-partially-sighted.txt, section 5): where less than this
  // share of the lower two thirds of the view has depth (low texture, glare), the left image
  // is searched for stair edges, and what it finds is told as "possible stairs".
  bool image_cue = true;
  double image_cue_below_share = 0.30;
};

}  // namespace stepguard
