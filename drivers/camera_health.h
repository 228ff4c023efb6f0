#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "drivers/camera_event.h"

namespace stepguard {

// The loss-and-return bookkeeping every live source shares (V4L2, libcamera, OpenNI2): a
// loss is counted and told at once, and only once until the camera is back; its return is
// counted and told once; reopening is tried with a backoff doubling from 0.1 s to
// reopen_max_s, reset by a return. How a source waits for the next attempt is its own
// (poll() on an eventfd, a condition variable). Used by the capture thread alone.
class CameraHealth {
 public:
  using EventCallback = std::function<void(const CameraEvent& event)>;

  CameraHealth(double reopen_max_s, EventCallback on_event, CaptureStats& stats);

  // The camera failed: told unless this loss was told already. Then, once the source has
  // torn the camera down, retry_later().
  void lost(std::string device, const std::string& reason);
  // The next attempt is due one backoff from now, and the backoff doubles.
  void retry_later();
  // The camera streams (again): told if it had been lost; the backoff starts over.
  void back(const std::string& device);

  bool is_lost() const { return lost_; }
  // CLOCK_MONOTONIC of the next reopen attempt.
  std::int64_t next_attempt_mono_ns() const { return next_attempt_mono_ns_; }

 private:
  double reopen_max_s_;
  EventCallback on_event_;
  CaptureStats& stats_;
  bool lost_ = false;
  double backoff_s_ = 0.1;
  std::int64_t next_attempt_mono_ns_ = 0;
};

}  // namespace stepguard
