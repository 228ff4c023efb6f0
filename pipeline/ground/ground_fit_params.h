#pragma once

namespace stepguard {

// Parameters of the per-frame ground fit: RANSAC on the disparity image's floor region
// (robotic-sensing-partially-sighted.txt, section 3.2, eq. 3), then least squares on the
// inliers. The plausibility limits are how far the fitted floor may lie from the
// configured mount before it is taken for something else (the lower floor beyond a curb,
// a wall, a ramp).
struct GroundFitParams {
  double contamination = 0.75;       // eq. 3's epsilon: the worst share of non-floor points
  double confidence = 0.99;          // eq. 3's Upsilon: chance of one all-floor sample
  double inlier_tolerance_m = 0.02;  // a point within this height of the plane supports it
  double min_inlier_share = 0.35;    // less support than this among the region's points: no fit
  int min_points = 50;               // fewer valid points in the region: no fit
  int max_points = 1200;             // the region is sampled on a grid down to this many points
  double region_distance_m = 1.2;    // floor nearer than this is where ground is expected
  // A fitted height this far from the mount's is not the user's floor. The rig rides at a
  // nearly constant height over the floor under the user (a few cm of bob on a body), so a
  // plane much lower is the level beyond an edge, and one much higher a straddle of both
  // levels; it must stay below the classifier's margins, or the tracker could take the
  // lower level for the floor and hide the drop.
  double max_height_change_m = 0.03;
  double max_tilt_change_deg = 15.0;  // same for the tilt
  double max_roll_change_deg = 15.0;  // same for the roll
  // The floor right in front of the user's feet: the nearest rows of the region, this share
  // of them (at the seed mount, 0.4 is the floor from 0.62 m to 0.76 m). Every plane found
  // is measured against the points seen there (GroundFit::near_offset_m, near_floor), so
  // that the tracker can refuse a plane that leaves that floor: one through the level beyond
  // an edge, tilted to pass the height check. A larger share reads the near floor's own
  // tilt better (over more depth) but reaches nearer to an edge ahead.
  double near_floor_share = 0.4;
};

}  // namespace stepguard
