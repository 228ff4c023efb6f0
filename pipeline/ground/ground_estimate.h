#pragma once

#include <cstdint>
#include <string_view>

#include "pipeline/geometry/mount.h"
#include "pipeline/ground/gait_model.h"
#include "pipeline/ground/ground_plane_fitter.h"

namespace stepguard {

// Where the ground estimate of a frame came from.
enum class GroundState : std::uint8_t {
  kFixed,      // tracking is off: the configured mount
  kTracked,    // this frame's fit was fused
  kPredicted,  // no usable fit: carried by the motion model from the last one
  kLost,       // no usable fit for lost_after_s: the configured mount again
};

std::string_view to_string(GroundState state);

// Why the tracker refused a fit the fitter found.
enum class GroundRejection : std::uint8_t {
  kNone,       // no fit was refused this frame
  kStraddle,   // its residual: a plane tilted to pass between two levels
  kNearFloor,  // it leaves the floor right in front of the user's feet: the level below
  kAttitude,   // its tilt or roll is beyond what the gyroscope or the gait model predict
  kJump,       // further from the prediction than the filter's gate: a jump walking cannot make
};

std::string_view to_string(GroundRejection rejection);

// The ground a frame is classified against, and how it was found.
struct GroundEstimate {
  GroundState state = GroundState::kFixed;
  Mount mount;                // the camera's pose over the floor for this frame
  bool fit_found = false;     // this frame's fit found a floor
  bool fit_rejected = false;  // ... but the tracker refused it
  GroundRejection rejection = GroundRejection::kNone;  // why
  GroundFitRefusal refusal = GroundFitRefusal::kNone;  // why no floor was found
  double inlier_share = 0.0;
  GaitState gait = GaitState::kUnknown;
  double lost_s = 0.0;         // total time spent lost since the start
  bool gyro = false;           // tilt and roll were carried from the last frame by the gyroscope
  double tilt_bias_dps = 0.0;  // the gyroscope's bias on each axis, as estimated so far
  double roll_bias_dps = 0.0;
};

}  // namespace stepguard
