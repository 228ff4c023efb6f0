#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace stepguard {

// Paces a recording's frames at their recorded times, as the cameras delivered them, and
// keeps timestamps increasing when a recording loops. cancel() wakes a waiting reader at
// once, from any thread. Shared by the stereo and the depth replays.
class ReplayClock {
 public:
  explicit ReplayClock(bool realtime) : realtime_(realtime) {}

  // Waits until the frame stamped t_ns is due, the first frame (stamped first_t_ns) being
  // due at the first call; returns at once when not realtime. False once cancelled.
  bool wait_due(std::int64_t t_ns, std::int64_t first_t_ns);

  // CLOCK_MONOTONIC of the frame stamped t_ns: when it was due, or, as fast as possible,
  // read_start_ns (the moment its reading began, so latencies include the decoding).
  std::int64_t capture_mono_ns(std::int64_t t_ns, std::int64_t first_t_ns,
                               std::int64_t read_start_ns) const;

  void cancel();
  bool cancelled();

  // What to add to a recording's timestamps each time it starts again: its length and
  // one mean frame period, so the first frame of the next loop follows the last.
  static std::int64_t loop_length_ns(std::int64_t first_t_ns, std::int64_t last_t_ns,
                                     std::size_t frames);
  // The offset of the next loop into `offset_ns`; false when its last frame's timestamp
  // would pass 2^63 ns (a recording stamped near the end of the int64 range).
  static bool next_loop_offset(std::int64_t first_t_ns, std::int64_t last_t_ns, std::size_t frames,
                               std::int64_t& offset_ns);

 private:
  bool realtime_;
  std::int64_t start_mono_ns_ = 0;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool cancelled_ = false;  // guarded by mutex_
};

}  // namespace stepguard
