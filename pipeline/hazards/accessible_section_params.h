#pragma once

namespace stepguard {

// Parameters of the accessible section (accessible-section-detection.txt, section 4):
// disparity gradients on blocks, grown from the image bottom over blocks oriented as the
// floor. Block sizes are given for 480 image rows (the paper's 32 x 32) and scale with the
// working resolution.
struct AccessibleSectionParams {
  bool enabled = true;
  int block_px = 32;                  // the paper's block, at 480 rows
  int fine_block_px = 16;             // the finer scale, for the section's edges
  double angle_tolerance_deg = 22.5;  // the paper's pi/8 off the floor's gradient direction
  double gradient_ratio = 2.0;        // and within this factor of its magnitude (walls, edges)
  double height_tolerance_m = 0.05;   // and this close to the floor (a curb is not reachable)
  double min_valid_share = 0.5;       // a block with less depth than this is not read
  double width_at_m = 1.0;            // the free path's width is measured this far ahead
};

}  // namespace stepguard
