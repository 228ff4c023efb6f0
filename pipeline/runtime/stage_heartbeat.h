#pragma once

#include <atomic>
#include <cstdint>

namespace stepguard {

// Whether a stage thread is stuck: when it took up the item it is working on, or nothing
// while it waits for one. A stage that waits is alive (a lost camera is a fault told to
// the user, not a stall); one busy with a single item far longer than any item takes is
// stalled, and the service stops its watchdog pings so that systemd restarts it. Written
// by the stage's thread, read by the service's; relaxed atomics suffice for a time.
class StageHeartbeat {
 public:
  void begin(std::int64_t now_ns) { busy_since_ns_.store(now_ns, std::memory_order_relaxed); }
  void end() { busy_since_ns_.store(0, std::memory_order_relaxed); }

  // How long the stage has been busy with its current item at now_ns; 0 while it waits.
  std::int64_t busy_ns(std::int64_t now_ns) const {
    const std::int64_t since = busy_since_ns_.load(std::memory_order_relaxed);
    return since != 0 ? now_ns - since : 0;
  }

 private:
  std::atomic<std::int64_t> busy_since_ns_{0};
};

}  // namespace stepguard
