#include "pipeline/health/frozen_camera_detector.h"

namespace stepguard {

bool FrozenCameraDetector::update(std::int64_t t_ns, double change_grey, bool moving) {
  const std::int64_t dt_ns = have_last_ && t_ns > last_t_ns_ ? t_ns - last_t_ns_ : 0;
  have_last_ = true;
  last_t_ns_ = t_ns;
  if (change_grey < 0.0) {
    return frozen_;  // nothing to compare with (the first frame, a restart): no news
  }
  if (change_grey >= params_.same_change_grey) {
    same_since_ns_ = -1;
    identical_since_ns_ = -1;
    moving_same_ns_ = 0;
    frozen_ = false;
    return frozen_;
  }
  // The run starts at the frame before the first repeat: that one was the image repeated.
  if (same_since_ns_ < 0) {
    same_since_ns_ = t_ns - dt_ns;
  }
  if (change_grey == 0.0) {
    if (identical_since_ns_ < 0) {
      identical_since_ns_ = t_ns - dt_ns;
    }
  } else {
    identical_since_ns_ = -1;
  }
  if (moving) {
    moving_same_ns_ += dt_ns;
  }
  const bool moving_frozen = static_cast<double>(moving_same_ns_) >= params_.moving_after_s * 1e9;
  const bool still_frozen =
      identical_since_ns_ >= 0 && params_.still_after_s > 0.0 &&
      static_cast<double>(t_ns - identical_since_ns_) >= params_.still_after_s * 1e9;
  frozen_ = frozen_ || moving_frozen || still_frozen;
  return frozen_;
}

double FrozenCameraDetector::same_for_s() const {
  return same_since_ns_ < 0 ? 0.0 : static_cast<double>(last_t_ns_ - same_since_ns_) * 1e-9;
}

}  // namespace stepguard
