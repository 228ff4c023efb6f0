#pragma once

#include <cstdint>

#include "pipeline/health/frozen_camera_params.h"

namespace stepguard {

// A camera that keeps delivering the same image (a stuck sensor, a driver repeating its
// last buffer) still streams, so the source cannot tell it is gone: its frames would read
// as whatever the last real one showed, a safe floor among them. This catches it from the
// frames' change (pipeline/health/frame_change.h) and the rig's motion:
//   - the same image again (change below same_change_grey) for moving_after_s while the
//     gyroscope or the gait model says the rig moves: nothing moving sees an unchanged view;
//   - exactly the same image (change 0) for still_after_s, whatever the motion: a real
//     sensor's read noise changes every frame, even when the rig stands still.
// It clears on the first frame that changes. Pure logic over the time passed in.
class FrozenCameraDetector {
 public:
  explicit FrozenCameraDetector(const FrozenCameraParams& params) : params_(params) {}

  // One frame at t_ns: change_grey is the smaller of its views' changes (-1 when there was
  // nothing to compare with), moving whether the rig was seen to move. Returns frozen().
  bool update(std::int64_t t_ns, double change_grey, bool moving);

  bool frozen() const { return frozen_; }
  // How long the image has been the same, as of the last update (0 when it changed).
  double same_for_s() const;

 private:
  FrozenCameraParams params_;
  bool frozen_ = false;
  std::int64_t last_t_ns_ = 0;
  bool have_last_ = false;
  std::int64_t same_since_ns_ = -1;       // first frame of the run of same images
  std::int64_t identical_since_ns_ = -1;  // ... of exactly identical ones
  std::int64_t moving_same_ns_ = 0;       // time of the run the rig was moving
};

}  // namespace stepguard
