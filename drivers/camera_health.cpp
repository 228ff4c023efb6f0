#include "drivers/camera_health.h"

#include <algorithm>
#include <utility>

#include "pipeline/runtime/clock.h"

namespace stepguard {

CameraHealth::CameraHealth(double reopen_max_s, EventCallback on_event, CaptureStats& stats)
    : reopen_max_s_(reopen_max_s), on_event_(std::move(on_event)), stats_(stats) {}

void CameraHealth::lost(std::string device, const std::string& reason) {
  // The person is told first; tearing down and waiting can follow.
  if (!lost_) {
    lost_ = true;
    ++stats_.losses;
    if (on_event_) {
      on_event_(CameraEvent{true, std::move(device), reason});
    }
  }
}

void CameraHealth::retry_later() {
  next_attempt_mono_ns_ = monotonic_ns() + seconds_to_ns(backoff_s_);
  backoff_s_ = std::min(2.0 * backoff_s_, reopen_max_s_);
}

void CameraHealth::back(const std::string& device) {
  backoff_s_ = 0.1;
  if (lost_) {
    lost_ = false;
    ++stats_.reopens;
    if (on_event_) {
      on_event_(CameraEvent{false, device, "streaming again"});
    }
  }
}

}  // namespace stepguard
