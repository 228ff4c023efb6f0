#pragma once

#include <cstdint>
#include <string_view>

#include "pipeline/ground/ground_estimate.h"
#include "pipeline/hazards/free_path.h"
#include "pipeline/hazards/obstacle_report.h"
#include "pipeline/hazards/staircase_model.h"
#include "pipeline/health/calibration_health.h"

namespace stepguard {

// The seed classifier's three classes (Algorithm 2), plus unknown for a frame whose
// depth is too sparse to tell: such a frame must never read as a safe floor.
enum class DropOffState : std::uint8_t { kUnknown, kSafe, kWarning, kDanger };

// Which third of the image a hazard lies in, seen from the user.
enum class Side : std::uint8_t { kNone, kLeft, kCentre, kRight };

std::string_view to_string(DropOffState state);
std::string_view to_string(Side side);

// The drop-off part of a frame's hazard report.
struct DropOffResult {
  DropOffState state = DropOffState::kUnknown;
  double distance_m = -1.0;  // floor distance to the nearest drop edge seen, -1 when none
  Side side = Side::kNone;
  double lower_ratio = 0.0;        // share of valid lower-band pixels below T_Gl (Algorithm 1, R)
  double upper_ratio = 0.0;        // same for the upper band and T_Gu
  double lower_valid_share = 0.0;  // share of lower-band pixels with valid depth
  double upper_valid_share = 0.0;
};

// Everything the perception stages say about one frame.
struct HazardReport {
  std::uint64_t frame_index = 0;
  std::int64_t t_ns = 0;          // capture timestamp of the frame (sensor clock)
  std::int64_t t_mono_ns = 0;     // CLOCK_MONOTONIC when the frame entered the pipeline
  std::int64_t match_ns = 0;      // time spent rectifying and matching this frame
  std::int64_t perceive_ns = 0;   // time spent classifying it
  std::int64_t ground_ns = 0;     // ... of which fitting and tracking the ground
  std::int64_t obstacles_ns = 0;  // ... of which finding obstacles
  std::int64_t free_path_ns = 0;  // ... of which the accessible section
  std::int64_t staircase_ns = 0;  // ... of which the staircase model (0 on frames it skips)
  DropOffResult dropoff;
  ObstacleReport obstacles;        // what stands on the floor ahead, per bearing sector
  FreePath free_path;              // the directly accessible floor: which way, how far, how wide
  StaircaseModel staircase;        // the last staircase model (it runs every n-th frame)
  GroundEstimate ground;           // the floor the frame was classified against
  double valid_depth_share = 0.0;  // share of the classified view with valid depth
  // Mean grey level (0..255) of the rectified left view, telling a blind window that is
  // dark from one that is not; -1 where no camera image was measured (a depth camera sees
  // in the dark).
  double mean_grey = -1.0;
  // The cameras keep delivering the same image while the rig moves, or exactly the same for
  // long (pipeline/health/frozen_camera_detector.h): the frame is not read (unknown), and the
  // arbiter raises the camera's fault.
  bool camera_frozen = false;
  double frame_change_grey = -1.0;  // the views' change since the previous pair, grey levels
  // The online calibration check; while it says kNeedsCheck the frame is not read either.
  CalibrationHealth calibration;
};

}  // namespace stepguard
