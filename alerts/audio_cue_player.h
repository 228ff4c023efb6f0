#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>
#include <vector>

#include "alerts/audio_params.h"
#include "alerts/cue.h"
#include "alerts/cue_output.h"
#include "alerts/pcm_output.h"
#include "pipeline/runtime/latency_recorder.h"

namespace stepguard {

// Spoken phrases, synthesised ahead of time: mono S16 at the player's sample rate.
struct CuePhrases {
  std::vector<std::int16_t> danger;
  std::vector<std::int16_t> fault;        // the cameras are gone, and any fault without its own
  std::vector<std::int16_t> blind;        // FaultKind::kCannotSee
  std::vector<std::int16_t> dark;         // FaultKind::kTooDark
  std::vector<std::int16_t> stall;        // FaultKind::kStalled
  std::vector<std::int16_t> calibration;  // FaultKind::kCalibration
  std::vector<std::int16_t> stairs_up;
  std::vector<std::int16_t> stairs_down;
  std::vector<std::int16_t> stairs_possible;
  std::vector<std::int16_t> imu_lost;  // Notice::kImuLost

  // The phrase for a fault of this kind: its own, else the camera fault's.
  const std::vector<std::int16_t>& for_fault(FaultKind kind) const;
  // The phrase for a staircase going this way (empty for kNone).
  const std::vector<std::int16_t>& for_stairs(StairDirection direction) const;
};

// Plays cues on a thread of its own (navigation-assistance-rgbd.txt, section 6):
//   danger:  the danger phrase (unless said less than phrase_cooldown_s ago), then a beep
//            every danger_repeat_s while it lasts;
//   warning: a beep every warning_repeat_s;
//   stairs:  "stairs up", "stairs down" or "possible stairs", then the obstacle's double
//            beeps; a staircase that turns out to go the other way is told anew;
//   obstacle: two short beeps every obstacle_repeat_s;
//   fault:   a falling two-tone and the phrase of its kind ("camera fault", "cannot see",
//            "too dark", "system fault"), again every fault_repeat_s until it clears, so a
//            device that cannot see never sounds like a quiet, safe floor; a fault that
//            changes its kind is told anew at once;
//   none:    silence.
// A notice (alerts/cue.h) of the IMU lost is a rising two-tone and its phrase ("motion
// sensor lost"), played while nothing lies ahead (cue none) and nothing else sounds; any
// cue cuts it off, and it is told again in full once clear. (A notice of the audio lost is
// for the motors.)
class AudioCuePlayer : public CueOutput {
 public:
  // on_device(message, working): the device failed (working = false) or came back.
  using DeviceReport = std::function<void(std::string_view message, bool working)>;

  AudioCuePlayer(const AudioParams& params, PcmOutput& output, CuePhrases phrases,
                 DeviceReport on_device);
  ~AudioCuePlayer() override;

  AudioCuePlayer(const AudioCuePlayer&) = delete;
  AudioCuePlayer& operator=(const AudioCuePlayer&) = delete;

  void start();
  void stop();

  // A cue change, from the alert thread at now_mono_ns; returns at once.
  void on_cue(const CueEvent& event, std::int64_t now_mono_ns) override;
  // The current hazard's distance and side, each frame: later beeps follow them.
  void on_hazard(double distance_m, Side side) override;
  void on_notice(Notice notice, std::int64_t now_mono_ns) override;

  // From a cue change to its first sample leaving the device (write time plus what was
  // queued ahead of it). Read after stop().
  LatencySummary latency() const { return latency_.summarise(); }
  std::uint64_t sounds_started() const { return sounds_started_; }
  // Notices played to their end.
  std::uint64_t notices_told() const { return notices_told_.load(std::memory_order_relaxed); }

 private:
  void run();
  void play_period(std::int64_t now_ns);
  void start_sound(std::int64_t now_ns, bool first);
  void start_notice(std::int64_t now_ns);
  std::size_t append_tone(std::size_t at, double frequency_hz, double duration_s, double pan);
  void wait_for_device();

  AudioParams params_;
  PcmOutput& output_;
  CuePhrases phrases_;
  DeviceReport on_device_;

  std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<CueEvent> pending_;  // guarded by mutex_
  std::int64_t pending_mono_ns_ = 0;
  bool imu_notice_pending_ = false;  // guarded by mutex_
  bool running_ = false;             // guarded by mutex_
  std::atomic<double> distance_m_{-1.0};
  std::atomic<Side> side_{Side::kNone};

  // Player thread only.
  Cue cue_ = Cue::kNone;
  FaultKind fault_ = FaultKind::kNone;             // why, while cue_ is kFault
  StairDirection stairs_ = StairDirection::kNone;  // which way, while cue_ is kStairs
  bool quiet_ = false;               // the cue is held quietly: the user stands still before it
  bool imu_notice_waiting_ = false;  // the IMU notice is still to be told
  bool notice_playing_ = false;      // clip_ is the notice
  std::atomic<std::uint64_t> notices_told_{0};
  std::vector<std::int16_t> clip_;  // the sound being played, allocated once
  std::size_t clip_frames_ = 0;
  std::size_t clip_at_ = 0;           // next frame of clip_ to write
  std::vector<std::int16_t> period_;  // one period of output
  std::size_t period_frames_ = 0;
  std::int64_t next_sound_ns_ = 0;      // when the current cue sounds again
  std::int64_t cue_mono_ns_ = -1;       // when the cue whose first sample is due changed
  std::int64_t stream_ns_ = 0;          // clock time the next period is due to be heard
  std::int64_t danger_phrase_ns_ = -1;  // stream time the danger phrase was last said
  LatencyRecorder latency_{1024};
  std::uint64_t sounds_started_ = 0;
  std::thread thread_;
};

}  // namespace stepguard
