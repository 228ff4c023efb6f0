#pragma once

#include <atomic>
#include <cstdint>
#include <string>

namespace stepguard {

// Counters of live capture, for the log, `stepguard bench` and the tests. Written by the
// capture thread, read from any.
struct CaptureStats {
  std::atomic<std::uint64_t> delivered{0};       // pairs handed to the pipeline
  std::atomic<std::uint64_t> unpaired{0};        // frames with no partner within tolerance
  std::atomic<std::uint64_t> superseded{0};      // frames replaced by a newer one unread
  std::atomic<std::uint64_t> driver_dropped{0};  // gaps in the drivers' frame sequence
  std::atomic<std::uint64_t> corrupt{0};         // frames the drivers flagged as corrupt
  std::atomic<std::uint64_t> losses{0};          // times the cameras were lost
  std::atomic<std::uint64_t> reopens{0};         // times they came back
  std::atomic<std::int64_t> last_latency_ns{0};  // driver timestamp to delivery, last pair
  std::atomic<std::int64_t> last_hold_ns{0};  // dequeue of its older frame to delivery, last pair
};

// A change of the cameras' health, as the source sees it.
struct CameraEvent {
  bool lost = false;   // true: frames stopped; false: they are back
  std::string device;  // the device that failed (or the first one, on recovery)
  std::string reason;  // why, in words ("capture failed: No such device", "no frame for 0.5 s")
};

}  // namespace stepguard
