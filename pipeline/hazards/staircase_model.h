#pragma once

#include <cstdint>
#include <string_view>

namespace stepguard {

// Which way a staircase goes from the user's floor; kPossible: the left image shows a
// staircase's edges where the depth is too sparse to model one (robotic-sensing section 5).
enum class StairDirection : std::uint8_t { kNone, kUp, kDown, kPossible };

std::string_view to_string(StairDirection direction);

// The staircase part of a frame's hazard report (staircase-detection-modelling-rgbd.txt,
// section 5.2): the PCA model of the steps in view.
struct StaircaseModel {
  StairDirection direction = StairDirection::kNone;  // kNone: no staircase seen
  int steps = 0;             // steps seen (levels other than the user's floor)
  double riser_m = 0.0;      // mean height between consecutive levels
  double tread_m = 0.0;      // mean distance between consecutive step edges (0 with one step)
  double width_m = 0.0;      // of the widest step
  double distance_m = 0.0;   // horizontal distance to the first step's edge
  double bearing_deg = 0.0;  // of the first step's centre, negative left
  double yaw_deg = 0.0;      // the stairs' direction against the camera's, positive right
  std::int64_t t_ns = 0;     // capture time of the frame it was modelled on (the stage runs
                             // at a lower rate; 0: never)
};

}  // namespace stepguard
