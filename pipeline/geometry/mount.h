#pragma once

namespace stepguard {

// Where the stereo rig sits relative to the floor the user stands on: the height of the
// left camera's optical centre above it, how far the optical axis points below the
// horizontal, and how far the rig is rolled about that axis. The configured mount is the
// initial guess and the fallback; the ground tracker estimates the same three per frame.
// The seed paper's mount (descending-stairs-low-power-stereo.txt, section 4) is 0.78 m
// and 52 degrees from vertical, i.e. 38 degrees below the horizontal.
struct Mount {
  double camera_height_m = 0.78;
  double tilt_deg = 38.0;  // optical axis below the horizontal, positive looking down
  double roll_deg = 0.0;   // about the optical axis, positive when down leans to image +x
};

}  // namespace stepguard
