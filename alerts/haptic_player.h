#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>

#include "alerts/cue.h"
#include "alerts/cue_output.h"
#include "alerts/haptic_params.h"
#include "alerts/haptic_pattern.h"
#include "alerts/motor_lines.h"
#include "pipeline/runtime/latency_recorder.h"

namespace stepguard {

// Runs the motor patterns (alerts/haptic_pattern.h) on a thread of its own, asking for
// real-time priority (SCHED_FIFO) so that vision cannot delay an edge; it sleeps until the
// pattern's next edge or a new cue, whichever comes first. A new cue takes over at once.
// The motors stop when the player stops. A line that fails is reported through on_error
// (once until it works again); the player goes on trying at every edge.
class HapticPlayer : public CueOutput {
 public:
  using ErrorReport = std::function<void(std::string_view message)>;

  HapticPlayer(const HapticParams& params, const PulseRange& range, MotorLines& lines,
               ErrorReport on_error);
  ~HapticPlayer() override;

  HapticPlayer(const HapticPlayer&) = delete;
  HapticPlayer& operator=(const HapticPlayer&) = delete;

  void start();
  void stop();

  // A cue change, from the alert thread at now_mono_ns; returns at once.
  void on_cue(const CueEvent& event, std::int64_t now_mono_ns) override;
  // The current hazard's distance and side, each frame: a warning's pulse rate follows.
  void on_hazard(double distance_m, Side side) override;
  // A notice's rhythm (alerts/haptic_pattern.h) on every motor, once, as soon as nothing
  // lies ahead (cue none); one a cue cuts off is felt again in full after.
  void on_notice(Notice notice, std::int64_t now_mono_ns) override;

  // Notices felt in full.
  std::uint64_t notices_felt() const { return notices_felt_.load(std::memory_order_relaxed); }

  // From a cue change to the motors' first edge for it. Read after stop().
  LatencySummary latency() const { return latency_.summarise(); }
  // Whether the thread got SCHED_FIFO (CAP_SYS_NICE, or an RLIMIT_RTPRIO of 20: the unit
  // sets LimitRTPRIO=20 and grants no capability).
  bool realtime() const { return realtime_; }

 private:
  void run();
  void drive(std::uint8_t on);

  HapticParams params_;
  PulseRange range_;
  MotorLines& lines_;
  ErrorReport on_error_;

  std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<CueEvent> pending_;  // guarded by mutex_
  std::int64_t pending_mono_ns_ = 0;
  std::uint8_t pending_notices_ = 0;   // bit (1 << Notice) per notice waiting; guarded by mutex_
  std::uint64_t notice_requests_ = 0;  // on_notice calls; guarded by mutex_
  bool running_ = false;
  std::atomic<double> distance_m_{-1.0};
  std::atomic<Side> side_{Side::kNone};

  // Player thread only.
  std::uint8_t driven_ = 0;
  bool failing_ = false;
  Cue told_cue_ = Cue::kNone;              // the arbiter's cue, held quietly or not
  Notice notice_ = Notice::kNone;          // the notice being felt
  Notice next_notice_ = Notice::kImuLost;  // which goes first when both wait
  std::int64_t notice_start_ns_ = 0;
  std::atomic<std::uint64_t> notices_felt_{0};
  std::atomic<bool> realtime_{false};
  LatencyRecorder latency_{1024};
  std::thread thread_;
};

}  // namespace stepguard
