#include "daemon/alert_stage.h"

#include <cinttypes>
#include <string>

#include "pipeline/runtime/clock.h"

namespace stepguard {

namespace {

// The console's line for a cue; a fault's says why.
const char* cue_phrase(const CueEvent& event) {
  switch (event.cue) {
    case Cue::kNone:
      return "clear       floor ahead is safe";
    case Cue::kObstacle:
      return "OBSTACLE    something in the way";
    case Cue::kStairs:
      return event.stairs == StairDirection::kUp     ? "STAIRS      stairs up"
             : event.stairs == StairDirection::kDown ? "STAIRS      stairs down"
                                                     : "STAIRS      possible stairs";
    case Cue::kWarning:
      return "WARNING     drop-off ahead";
    case Cue::kDanger:
      return "DANGER      drop-off close";
    case Cue::kFault:
      break;
  }
  switch (event.fault) {
    case FaultKind::kTooDark:
      return "FAULT       too dark to see the floor";
    case FaultKind::kCamera:
      return "FAULT       camera lost";
    case FaultKind::kStalled:
      return "FAULT       no frames (a stage is stuck)";
    case FaultKind::kFrozen:
      return "FAULT       camera frozen (the same image again and again)";
    case FaultKind::kCalibration:
      return "FAULT       calibration check needed";
    case FaultKind::kNone:
    case FaultKind::kCannotSee:
      break;
  }
  return "FAULT       cannot see the floor";
}

}  // namespace

AlertStage::AlertStage(const ArbiterParams& params, Logger& logger, std::FILE* console,
                       std::FILE* json, std::vector<CueOutput*> outputs)
    : arbiter_(params),
      logger_(logger),
      console_(console),
      json_(json),
      outputs_(std::move(outputs)),
      last_report_mono_ns_(monotonic_ns()),
      notices_(params.notice_repeat_s) {}

void AlertStage::set_device_lost(Notice device, bool lost) {
  if (device == Notice::kImuLost) {
    imu_lost_.store(lost);
  } else if (device == Notice::kAudioLost) {
    audio_lost_.store(lost);
  }
}

void AlertStage::tell_notices(std::int64_t now_mono_ns) {
  notices_.set_lost(Notice::kImuLost, imu_lost_.load(), now_mono_ns);
  notices_.set_lost(Notice::kAudioLost, audio_lost_.load(), now_mono_ns);
  for (Notice notice = notices_.due(now_mono_ns); notice != Notice::kNone;
       notice = notices_.due(now_mono_ns)) {
    for (CueOutput* output : outputs_) {
      output->on_notice(notice, now_mono_ns);
    }
    const char* what = notice == Notice::kImuLost ? "IMU lost: the floor is tracked by vision alone"
                                                  : "audio lost: the motors alone tell the cues";
    if (console_ != nullptr) {
      std::fprintf(console_, "NOTICE      %s\n", what);
      std::fflush(console_);
    }
    logger_.log(LogLevel::kWarning, std::string("notice ") + what,
                {{"NOTICE", std::string(to_string(notice))},
                 {"TOLD", std::to_string(notices_.told(notice))}});
  }
}

void AlertStage::on_idle(std::int64_t now_mono_ns) {
  const std::int64_t silent_ns = now_mono_ns - last_report_mono_ns_;
  const auto event = source_lost_.load() ? arbiter_.source_lost(silent_ns, now_mono_ns)
                                         : arbiter_.frames_stopped(silent_ns, now_mono_ns);
  if (event) {
    announce(*event, now_mono_ns);
  }
  tell_notices(now_mono_ns);
}

void AlertStage::on_report(const HazardReport& report) {
  const std::int64_t now = monotonic_ns();
  last_report_mono_ns_ = now;
  reports_.fetch_add(1, std::memory_order_relaxed);
  if (first_t_ns_ < 0) {
    first_t_ns_ = report.t_ns;
  }
  const std::optional<CueEvent> event = arbiter_.update(report, now);
  // Beeps and pulses follow the hazard the cue tells: the obstacle's while it is an
  // obstacle, the drop edge's otherwise.
  const NearestObstacle hazard = arbiter_.hazard(report);
  if (hazard.distance_m >= 0.0) {
    for (CueOutput* output : outputs_) {
      output->on_hazard(hazard.distance_m, hazard.side);
    }
  }
  if (event) {
    announce(*event, now);
  }
  tell_notices(now);
  log_ground(report);
  log_calibration(report);
  if (json_ != nullptr) {
    const DropOffResult& d = report.dropoff;
    // Two calls: glibc's printf allocates a work area for one format of this many fields.
    std::fprintf(
        json_,
        "{\"t_ns\":%" PRId64 ",\"frame\":%" PRIu64
        ",\"state\":\"%.*s\",\"distance_m\":%.3f,\"side\":\"%.*s\","
        "\"valid_depth_share\":%.4f,\"lower_ratio\":%.4f,\"upper_ratio\":%.4f,"
        "\"cue\":\"%.*s\",\"match_ms\":%.3f,\"perceive_ms\":%.3f,\"latency_ms\":%.3f,"
        "\"frozen\":%s,",
        report.t_ns, report.frame_index, static_cast<int>(to_string(d.state).size()),
        to_string(d.state).data(), d.distance_m, static_cast<int>(to_string(d.side).size()),
        to_string(d.side).data(), report.valid_depth_share, d.lower_ratio, d.upper_ratio,
        static_cast<int>(to_string(arbiter_.cue()).size()), to_string(arbiter_.cue()).data(),
        static_cast<double>(report.match_ns) / 1e6, static_cast<double>(report.perceive_ns) / 1e6,
        static_cast<double>(now - report.t_mono_ns) / 1e6, report.camera_frozen ? "true" : "false");
    const GroundEstimate& g = report.ground;
    std::fprintf(json_,
                 "\"ground\":\"%.*s\",\"camera_height_m\":%.4f,\"tilt_deg\":%.3f,"
                 "\"roll_deg\":%.3f,\"gait\":\"%.*s\",",
                 static_cast<int>(to_string(g.state).size()), to_string(g.state).data(),
                 g.mount.camera_height_m, g.mount.tilt_deg, g.mount.roll_deg,
                 static_cast<int>(to_string(g.gait).size()), to_string(g.gait).data());
    const CalibrationHealth& c = report.calibration;
    std::fprintf(json_,
                 "\"calibration\":\"%.*s\",\"row_shift_px\":%.3f,\"row_max_offset_px\":%.3f,"
                 "\"row_correction_px\":%.3f}\n",
                 static_cast<int>(to_string(c.state).size()), to_string(c.state).data(),
                 c.measured.shift_px, c.max_offset_px, c.correction.shift_px);
    std::fflush(json_);
  }
}

void AlertStage::log_ground(const HazardReport& report) {
  const GroundEstimate& g = report.ground;
  ground_lost_s_ = g.lost_s;
  if (g.state == GroundState::kFixed) {
    return;
  }
  // Only losing and finding the floor are told: tracked and predicted alternate frame by
  // frame wherever a fit is refused, which is normal near an edge.
  const bool lost = g.state == GroundState::kLost;
  if (ground_seen_ && lost == ground_lost_) {
    return;
  }
  const bool first = !ground_seen_;
  ground_seen_ = true;
  ground_lost_ = lost;
  if (first && lost) {
    return;  // the start, before a first fit: nothing was lost
  }
  char lost_text[32], tilt_text[32], roll_text[32], height_text[32];
  std::snprintf(lost_text, sizeof lost_text, "%.2f", g.lost_s);
  std::snprintf(tilt_text, sizeof tilt_text, "%.2f", g.mount.tilt_deg);
  std::snprintf(roll_text, sizeof roll_text, "%.2f", g.mount.roll_deg);
  std::snprintf(height_text, sizeof height_text, "%.3f", g.mount.camera_height_m);
  logger_.log(lost ? LogLevel::kWarning : LogLevel::kInfo,
              lost ? "ground lost: classifying against the configured mount" : "ground tracked",
              {{"GROUND", std::string(to_string(g.state))},
               {"FIT", std::string(to_string(g.refusal))},
               {"FRAME", std::to_string(report.frame_index)},
               {"T_NS", std::to_string(report.t_ns)},
               {"LOST_S", lost_text},
               {"TILT_DEG", tilt_text},
               {"ROLL_DEG", roll_text},
               {"HEIGHT_M", height_text}});
}

void AlertStage::log_calibration(const HazardReport& report) {
  const CalibrationHealth& c = report.calibration;
  if (c.unresolvable && !unresolvable_logged_) {
    // Not a look's verdict but the rig's own: once is enough, the fault cue repeats it.
    unresolvable_logged_ = true;
    char tolerance[32];
    std::snprintf(tolerance, sizeof tolerance, "%.3f", c.tolerance_px);
    logger_.log(LogLevel::kWarning,
                "calibration check needed: this rig cannot resolve the drop-off margin at this "
                "working resolution (the margin moves the floor's disparity by " +
                    std::string(tolerance) +
                    " px at the warning distance, less than the matcher resolves: "
                    "dropoff.min_resolvable_px); a larger rectifier size or a longer baseline "
                    "can",
                {{"CALIBRATION", std::string(to_string(c.state))},
                 {"FRAME", std::to_string(report.frame_index)},
                 {"UNRESOLVABLE", "1"},
                 {"TOLERANCE_PX", tolerance}});
  }
  if (c.checks == calibration_checks_) {
    return;  // no new look since the last report
  }
  calibration_checks_ = c.checks;
  {
    const std::lock_guard lock(calibration_mutex_);
    calibration_ = c;
  }
  const RowOffsetModel moved{c.correction.shift_px - correction_logged_.shift_px,
                             c.correction.rotation - correction_logged_.rotation,
                             c.correction.scale - correction_logged_.scale};
  // Told when the verdict changes, or the correction moves by a tenth of a pixel anywhere
  // in a 640x480 view (the check resolves about that).
  if (c.state == calibration_logged_ && moved.max_abs_px(cv::Size(640, 480)) < 0.1) {
    return;
  }
  calibration_logged_ = c.state;
  correction_logged_ = c.correction;
  const auto text = [](double value) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.3f", value);
    return std::string(buffer);
  };
  const bool bad = c.state == CalibrationState::kNeedsCheck;
  const std::string what =
      bad ? "calibration check needed: the rows are out of line beyond what can be corrected"
      : c.state == CalibrationState::kCorrected ? "calibration corrected online: the rows moved"
      : c.state == CalibrationState::kGood      ? "calibration checked: the rows agree"
                                                : "calibration not yet checked";
  logger_.log(bad ? LogLevel::kWarning : LogLevel::kInfo, what,
              {{"CALIBRATION", std::string(to_string(c.state))},
               {"FRAME", std::to_string(report.frame_index)},
               {"ROW_SHIFT_PX", text(c.measured.shift_px)},
               {"ROW_ROTATION_DEG", text(c.measured.rotation * 180.0 / 3.14159265358979)},
               {"ROW_SCALE", text(c.measured.scale)},
               {"MAX_OFFSET_PX", text(c.max_offset_px)},
               {"SCALE_BIAS_PX", text(c.scale_bias_px)},
               {"FLOOR_BIAS_PX", text(c.floor_bias_px)},
               {"TOLERANCE_PX", text(c.tolerance_px)},
               {"CORRECTION_SHIFT_PX", text(c.correction.shift_px)},
               {"SAMPLES", std::to_string(c.samples)}});
}

void AlertStage::announce(const CueEvent& event, std::int64_t now_mono_ns) {
  for (CueOutput* output : outputs_) {
    output->on_cue(event, now_mono_ns);
  }
  ++cue_changes_;
  cue_.store(event.cue, std::memory_order_relaxed);
  const double t_s = first_t_ns_ < 0 ? 0.0 : static_cast<double>(event.t_ns - first_t_ns_) / 1e9;
  const double latency_ms = static_cast<double>(event.latency_ns) / 1e6;
  char distance[32] = "";
  if (event.distance_m >= 0.0 && (event.cue == Cue::kObstacle || event.cue == Cue::kStairs ||
                                  event.cue == Cue::kWarning || event.cue == Cue::kDanger)) {
    std::snprintf(distance, sizeof distance, " at %.2f m", event.distance_m);
  }
  // The same cue again is a change of quiet, except a fault that changed its kind.
  const bool kind_change =
      (event.cue == Cue::kFault && event.previous == Cue::kFault) || event.retold;
  const bool quiet_change = event.cue == event.previous && !kind_change;
  const char* phrase = cue_phrase(event);
  if (console_ != nullptr && quiet_change) {
    std::fprintf(console_, "[%7.2f s] frame %5" PRIu64 "  %s: %s\n", t_s, event.frame_index,
                 event.quiet ? "standing still, told quietly" : "moving again", phrase);
    std::fflush(console_);
  } else if (console_ != nullptr) {
    std::fprintf(
        console_, "[%7.2f s] frame %5" PRIu64 "  %s%s%s%.*s  (latency %.0f ms)\n", t_s,
        event.frame_index, phrase, distance, event.side != Side::kNone && distance[0] ? ", " : "",
        event.side != Side::kNone && distance[0] ? static_cast<int>(to_string(event.side).size())
                                                 : 0,
        to_string(event.side).data(), latency_ms);
    std::fflush(console_);
  }
  char latency_text[32];
  std::snprintf(latency_text, sizeof latency_text, "%.1f", latency_ms);
  char distance_text[32];
  std::snprintf(distance_text, sizeof distance_text, "%.2f", event.distance_m);
  // A console already shows the change; the log keeps it at debug then, unless it is the journal.
  const LogLevel level = console_ != nullptr && !logger_.to_journal() ? LogLevel::kDebug
                         : event.cue == Cue::kNone                    ? LogLevel::kInfo
                                                                      : LogLevel::kWarning;
  logger_.log(
      level,
      std::string("cue ") + std::string(to_string(event.cue)) +
          (quiet_change ? (event.quiet ? " quiet (standing still)" : " again (moving)") : "") +
          (event.cue == Cue::kFault ? " (" + std::string(to_string(event.fault)) + ")" : ""),
      {{"HAZARD", event.cue == Cue::kObstacle ? "obstacle"
                  : event.cue == Cue::kStairs ? "stairs"
                                              : "dropoff"},
       {"STAIRS", std::string(to_string(event.stairs))},
       {"STEPS", std::to_string(event.steps)},
       {"CUE", std::string(to_string(event.cue))},
       {"PREVIOUS_CUE", std::string(to_string(event.previous))},
       {"FAULT_KIND", std::string(to_string(event.fault))},
       {"QUIET", event.quiet ? "1" : "0"},
       {"FRAME", std::to_string(event.frame_index)},
       {"T_NS", std::to_string(event.t_ns)},
       {"DISTANCE_M", distance_text},
       {"SIDE", std::string(to_string(event.side))},
       {"LATENCY_MS", latency_text}});
}

}  // namespace stepguard
