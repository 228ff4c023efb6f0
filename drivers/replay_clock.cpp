#include "drivers/replay_clock.h"

#include <algorithm>
#include <chrono>

#include "pipeline/runtime/clock.h"

namespace stepguard {

bool ReplayClock::wait_due(std::int64_t t_ns, std::int64_t first_t_ns) {
  std::unique_lock lock(mutex_);
  if (realtime_) {
    if (start_mono_ns_ == 0) {
      start_mono_ns_ = monotonic_ns();
    }
    const std::int64_t due = start_mono_ns_ + (t_ns - first_t_ns);
    // steady_clock is CLOCK_MONOTONIC on Linux, the clock `due` is on.
    wake_.wait_for(lock, std::chrono::nanoseconds(std::max<std::int64_t>(0, due - monotonic_ns())),
                   [this] { return cancelled_; });
  }
  return !cancelled_;
}

std::int64_t ReplayClock::capture_mono_ns(std::int64_t t_ns, std::int64_t first_t_ns,
                                          std::int64_t read_start_ns) const {
  return realtime_ ? start_mono_ns_ + (t_ns - first_t_ns) : read_start_ns;
}

void ReplayClock::cancel() {
  {
    std::lock_guard lock(mutex_);
    cancelled_ = true;
  }
  wake_.notify_all();
}

bool ReplayClock::cancelled() {
  std::lock_guard lock(mutex_);
  return cancelled_;
}

std::int64_t ReplayClock::loop_length_ns(std::int64_t first_t_ns, std::int64_t last_t_ns,
                                         std::size_t frames) {
  const std::int64_t period =
      frames > 1 ? (last_t_ns - first_t_ns) / static_cast<std::int64_t>(frames - 1) : 50'000'000;
  return last_t_ns - first_t_ns + period;
}

bool ReplayClock::next_loop_offset(std::int64_t first_t_ns, std::int64_t last_t_ns,
                                   std::size_t frames, std::int64_t& offset_ns) {
  std::int64_t next = 0, last_of_next = 0;
  if (__builtin_add_overflow(offset_ns, loop_length_ns(first_t_ns, last_t_ns, frames), &next) ||
      __builtin_add_overflow(last_t_ns, next, &last_of_next)) {
    return false;
  }
  offset_ns = next;
  return true;
}

}  // namespace stepguard
