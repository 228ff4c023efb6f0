#pragma once

namespace stepguard {

// Where the stereo rig sits: the height of the left camera's optical centre above the
// floor the user stands on, and how far its optical axis points below the horizontal.
// The seed paper's mount (descending-stairs-low-power-stereo.txt, section 4) is 0.78 m
// and 52 degrees from vertical, i.e. 38 degrees below the horizontal.
struct Mount {
  double camera_height_m = 0.78;
  double tilt_deg = 38.0;  // optical axis below the horizontal, positive looking down
};

}  // namespace stepguard
