#pragma once

namespace stepguard {

// Parameters of the seed drop-off classifier (descending-stairs-low-power-stereo.txt,
// Algorithms 1 and 2). The paper splits the image into upper and lower halves; at its
// mount those halves are the floor from 1.00 m to 1.69 m and from 0.62 m to 1.00 m. Here
// the bands are given in metres of floor distance, so a different mount keeps the same
// meaning for the user, and the image rows of each band follow from the mount.
//
// The ground thresholds T_Gu and T_Gl are heights below the camera's horizontal plane;
// they are configured as a margin below the floor (T_G = camera height + margin) so that
// a new mount height does not silently move them.
struct DropOffParams {
  double danger_distance_m = 1.00;   // floor nearer than this is the lower band
  double warning_distance_m = 1.69;  // floor from danger_distance_m to this is the upper band
  double t_gl_margin_m = 0.04;       // T_Gl - camera height
  double t_gu_margin_m = 0.04;       // T_Gu - camera height
  double t_rl = 0.02;                // T_Rl: below-ground share raising the lower band
  double t_ru = 0.02;                // T_Ru: same for the upper band
  double min_valid_share = 0.30;     // less valid depth than this in a band: unknown
  double histogram_bin_m = 0.01;     // bin width of Algorithm 1's height histogram
  double edge_row_share = 0.25;      // a row whose below-ground share reaches this is past the edge
  // The bands hold the floor within this of the camera's heading, either side: the
  // rollator's path (about 0.6 m wide) with room to veer. A 36 degree view at the paper's
  // mount (the scene generator's rig) sees about that much of the bands, 0.4 m either side
  // at 1 m and 0.6 m at 1.69 m; a Kinect's 70 degrees sees 1.2 m to either side at 1.69 m,
  // where beside a staircase up it reads the floor 4 to 7 cm low
  // (../shared/data/real/kinect2-stairs: a drop-off warning at 1.57 m on a safe floor). A
  // drop beside the path is not in the way.
  double corridor_half_width_m = 0.5;
  // The smallest systematic disparity step the matcher resolves on a floor. A drop of the
  // margin at the warning distance moves the floor's disparity by disparity_tolerance_px()
  // (pipeline/health/calibration_tolerance.h); a rig and working resolution that make it
  // smaller cannot tell a drop from the floor's own noise, and cry danger on a safe floor
  // (issue 23: a 30 mm baseline at 102x76 called 84 % of safe frames danger). Such a rig's
  // frames are unknown and it says "calibration check needed". Chosen on the robustness
  // matrix (scripts/robustness): 0.27 px of step resolved at 102x76 (60 mm baseline),
  // 0.14 px did not.
  double min_resolvable_px = 0.2;
};

}  // namespace stepguard
