#pragma once

namespace stepguard {

// The directly accessible section of a frame, summarised for the user: which way the
// floor reaches furthest, and how wide it is.
struct FreePath {
  bool seen = false;              // some of the floor in front of the user is accessible
  double bearing_deg = 0.0;       // of the column of blocks reaching furthest, negative left
  double reach_m = 0.0;           // how far ahead the accessible floor reaches there
  double width_m = 0.0;           // accessible width at AccessibleSectionParams::width_at_m
  double accessible_share = 0.0;  // share of the image that is accessible
};

}  // namespace stepguard
