#pragma once

namespace stepguard {

// Parameters of the staircase detector (staircase-detection-modelling-rgbd.txt, sections
// 4-5). The paper takes its risers from Spain's Technical Edification Code, 13 to 18.5 cm,
// with a tolerance of 6 cm. Real buildings have lower ones: the International Building Code
// allows 4 inches (10.2 cm), old and outdoor flights have 10 to 12 cm, and the real Kinect
// staircase of ../shared/data/real/kinect2-stairs measures 8.5 to 10 cm. So H_min is 10 cm
// here, and with the paper's tolerance a step lies 7 to 21.5 cm from the one below.
struct StaircaseParams {
  bool enabled = true;
  int every_n_frames = 2;           // runs on every n-th frame (the drop-off classifier on all)
  int cell_px = 4;                  // side of a grid cell at 240 rows, scaled with the working size
  double max_range_m = 4.0;         // cells further away are too coarse to model
  double horizontal_deg = 12.0;     // a cell whose plane tilts less than this is horizontal
  double vertical_deg = 20.0;       // ... within this of vertical, a wall or a riser
  double level_tolerance_m = 0.04;  // cells and regions this close in height are one level
  double riser_min_m = 0.10;        // H_min: the lowest riser built (IBC: 4 in)
  double riser_max_m = 0.185;       // H_max
  double riser_tolerance_m = 0.06;  // H_tol: levels differ by H_min - H_tol/2 .. H_max + H_tol/2
  double min_step_width_m = 0.50;   // a single step narrower than this is none (a box top)
  // Two or more steps, connected and with even risers, are a flight when this wide: section
  // 5.1 keeps its strict shape conditions for a single step, which a box top may mimic;
  // boxes do not stack into flights. Narrow flights (between walls, side stairs) are 0.6 m
  // wide, and the model reads a width about a tenth short (its cells' 3 to 97 % quantiles).
  double min_flight_width_m = 0.40;
  double min_level_area_m2 = 0.015;  // levels smaller than this are noise
  // The image cue (robotic-sensing-partially-sighted.txt, section 5): where less than this
  // share of the lower two thirds of the view has depth (low texture, glare), the left image
  // is searched for stair edges, and what it finds is told as "possible stairs".
  bool image_cue = true;
  double image_cue_below_share = 0.30;
};

}  // namespace stepguard
