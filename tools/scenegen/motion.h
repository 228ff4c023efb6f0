#pragma once

#include "tools/scenegen/scene.h"

namespace stepguard::scenegen {

// How far walking has turned and lifted the rig at a moment, on top of the rig's own tilt
// and camera height.
struct MotionOffset {
  double tilt_deg = 0.0;  // positive: looking further down
  double roll_deg = 0.0;
  double height_m = 0.0;  // positive: higher
};

// The scene's walking motion at t_s: the stride oscillation, faded in and out over half a
// second as the walker starts and stops (a standing walker's rig is still), plus bumps.
MotionOffset motion_at(const Scene& scene, double t_s);

}  // namespace stepguard::scenegen
