#pragma once

namespace stepguard {

// How per-frame drop-off states become cues the user feels and hears: a cue is raised
// when k of the last n frames call for it, and lowered only once it has been held hold_s
// since it was last confirmed and release_m readable frames in a row have called for
// less, so one noisy frame neither raises nor clears a danger.
struct ArbiterParams {
  int confirm_k = 3;           // frames of the window that must agree to raise a cue
  int confirm_n = 5;           // length of the confirmation window, frames
  double hold_s = 0.6;         // minimum time a cue stays on after its last confirmation
  int release_m = 3;           // readable frames in a row calling for less, to lower a cue
  double fault_after_s = 1.0;  // unknown depth for this long becomes a "cannot see" fault
  // An obstacle nearer than this is told (navigation-assistance-rgbd.txt, section 6: a
  // safety area of 2 m around the user); confirmed by k of n as the drop-off cues are, and
  // able to raise a cue from a window whose floor is unreadable, never to lower one.
  double obstacle_distance_m = 2.0;
  // A staircase whose first step is nearer than this is told ("stairs up", "stairs down",
  // "possible stairs"), above an obstacle (its risers are one) and below the drop-offs.
  double stairs_distance_m = 3.0;
  // A frame whose rectified left view averages below this grey level (0..255) is not read
  // (its depth is the sensor's noise), and a window blind with such frames is told as too
  // dark rather than "cannot see". 0 reads every frame and never tells darkness.
  double dark_grey_level = 20.0;
  // Standing still before a hazard already told: once the gait model says still and the
  // edge has stayed within still_distance_m for still_after_s, the cue is held quietly
  // (no repeats) until the user moves or the cue changes. 0 turns the quiet mode off.
  double still_after_s = 3.0;
  double still_distance_m = 0.10;
  // A device lost while the cameras still see (the IMU, the audio) is told at once, then
  // again this often until it returns. 0 tells it once.
  double notice_repeat_s = 60.0;
};

}  // namespace stepguard
