#pragma once

namespace stepguard {

// Parameters of the obstacle detector (robotic-sensing-partially-sighted.txt, section 1:
// "obstacles at least 10 cm high, at a range of up to 5 m"; section 6: belt motors ahead and
// about 15 degrees to each side). Points standing higher than min_height_m above the
// tracked floor are binned on a polar grid over the floor, clustered, and reported per
// bearing sector with the nearest distance.
struct ObstacleParams {
  bool enabled = true;
  double min_height_m = 0.10;  // a point this far above the floor stands on it
  double max_height_m = 2.00;  // above this it is a ceiling or a canopy, not in the way
  double max_range_m = 5.00;   // beyond this depth is too coarse to tell an obstacle
  int sectors = 3;             // bearing sectors across field_deg, left to right
  // The sectors' field, centred ahead; points outside are not reported. The default is
  // about what the rig sees (+-17.7 degrees at f = 500 px and 320 columns), so the three
  // sectors are centred near the belt paper's motors, ahead and +-15 degrees (section 6).
  double field_deg = 36.0;
  double min_area_m2 = 0.010;  // a cluster must cover this much surface (10 cm x 10 cm)
};

}  // namespace stepguard
