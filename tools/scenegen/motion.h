#pragma once

#include <string>
#include <vector>

#include "tools/scenegen/scene.h"

namespace stepguard::scenegen {

// How far walking has turned and lifted the rig at a moment, on top of the rig's own tilt
// and camera height.
struct MotionOffset {
  double tilt_deg = 0.0;  // positive: looking further down
  double roll_deg = 0.0;
  double height_m = 0.0;  // positive: higher
};

// Reads a motion trace: CSV rows t_s,tilt_deg,roll_deg (a '#' line is a comment), times
// rising. Throws SceneError naming path:line for a row it cannot use.
std::vector<MotionSample> read_motion_trace(const std::string& path);

// The scene's walking motion at t_s: the stride oscillation, faded in and out over half a
// second as the walker starts and stops (a standing walker's rig is still), plus bumps.
MotionOffset motion_at(const Scene& scene, double t_s);

}  // namespace stepguard::scenegen
