#pragma once

#include <atomic>
#include <cstdio>
#include <mutex>
#include <vector>

#include "alerts/arbiter.h"
#include "alerts/cue_output.h"
#include "alerts/device_notices.h"
#include "daemon/logger.h"
#include "pipeline/runtime/report_sink.h"

namespace stepguard {

// What the alert thread does with each report: the arbiter decides the cue; each change is
// logged with journald fields (HAZARD=, CUE=, FRAME=, DISTANCE_M=, LATENCY_MS=) and, for a
// person watching a replay, printed as a line on the console; optionally every frame is
// written as one JSON line for scripts and tests; each change is handed to the outputs the
// user feels and hears (audio, motors), and every frame's hazard distance and side with
// it, so beeps and pulses follow the edge. The ground tracker's losing and finding the floor
// is logged too (GROUND=, LOST_S=, TILT_DEG=, ROLL_DEG=, HEIGHT_M=), and so is each verdict
// and correction of the online calibration check (CALIBRATION=, ROW_SHIFT_PX=, ...).
// Formatting uses fixed buffers: a frame allocates nothing here (a log line is written only
// when something changed).
class AlertStage : public ReportSink {
 public:
  AlertStage(const ArbiterParams& params, Logger& logger, std::FILE* console, std::FILE* json,
             std::vector<CueOutput*> outputs = {});

  void on_report(const HazardReport& report) override;
  void on_idle(std::int64_t now_mono_ns) override;

  // The silence before the first report ("frames stopped" after arbiter.fault_after_s) is
  // counted from here: the pipeline's start, not the stage's making, since building the
  // stages and rendering speech can take seconds on a slow start. Before the threads start.
  void start_clock(std::int64_t now_mono_ns) { last_report_mono_ns_ = now_mono_ns; }

  // The source's cameras are gone (true) or back (false). Called from the capture thread;
  // the alert thread raises the fault at its next wake-up, within 100 ms.
  void set_source_lost(bool lost) { source_lost_.store(lost); }
  // A device lost (true) or back (false) while the cameras still see: Notice::kImuLost for
  // the IMU, kAudioLost for the audio device. Any thread; the alert thread tells it at its
  // next wake-up (alerts/device_notices.h), logged with NOTICE= and TOLD=.
  void set_device_lost(Notice device, bool lost);

  const Arbiter& arbiter() const { return arbiter_; }
  std::uint64_t cue_changes() const { return cue_changes_; }
  // Reports handled, and the cue the user is given now: for the service's status (any thread).
  std::uint64_t reports() const { return reports_.load(std::memory_order_relaxed); }
  Cue cue() const { return cue_.load(std::memory_order_relaxed); }
  // Time the ground was lost, as of the last report.
  double ground_lost_s() const { return ground_lost_s_; }
  // The calibration check's figures as of the last report (any thread: the service keeps
  // its correction from them).
  CalibrationHealth calibration() const {
    const std::lock_guard lock(calibration_mutex_);
    return calibration_;
  }

 private:
  void announce(const CueEvent& event, std::int64_t now_mono_ns);
  void log_ground(const HazardReport& report);
  void log_calibration(const HazardReport& report);
  void tell_notices(std::int64_t now_mono_ns);

  Arbiter arbiter_;
  Logger& logger_;
  std::FILE* console_;
  std::FILE* json_;
  std::vector<CueOutput*> outputs_;  // borrowed
  std::int64_t first_t_ns_ = -1;
  std::int64_t last_report_mono_ns_;  // when the last report came (or the pipeline started)
  std::uint64_t cue_changes_ = 0;
  std::atomic<bool> source_lost_{false};
  std::atomic<bool> imu_lost_{false};
  std::atomic<bool> audio_lost_{false};
  DeviceNotices notices_;
  std::atomic<std::uint64_t> reports_{0};
  std::atomic<Cue> cue_{Cue::kNone};
  bool ground_lost_ = false;
  bool ground_seen_ = false;  // a first report has told the ground's state
  double ground_lost_s_ = 0.0;
  mutable std::mutex calibration_mutex_;
  CalibrationHealth calibration_;         // guarded by calibration_mutex_
  std::uint32_t calibration_checks_ = 0;  // checks seen (a new one is copied out)
  bool unresolvable_logged_ = false;      // the rig's margin told unresolvable once
  CalibrationState calibration_logged_ = CalibrationState::kUnchecked;
  RowOffsetModel correction_logged_;
};

}  // namespace stepguard
