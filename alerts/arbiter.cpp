#include "alerts/arbiter.h"

#include <algorithm>
#include <cmath>

namespace stepguard {

namespace {

// Urgency order for raising: a confirmed danger preempts a fault (it is evidence of a real
// edge), and a fault preempts a warning (the device cannot see what lies ahead).
// An obstacle is told below both drop-off cues: an edge is a fall, a box a bump.
int urgency(Cue cue) {
  switch (cue) {
    case Cue::kNone:
      return 0;
    case Cue::kObstacle:
      return 1;
    case Cue::kStairs:
      return 2;
    case Cue::kWarning:
      return 3;
    case Cue::kFault:
      return 4;
    case Cue::kDanger:
      return 5;
  }
  return 0;
}

// The side of a bearing: the middle 12 degrees are ahead (the obstacle sectors' default).
Side side_of(double bearing_deg) {
  return bearing_deg < -6.0 ? Side::kLeft : bearing_deg > 6.0 ? Side::kRight : Side::kCentre;
}

// The hazard a cue tells: the obstacle's for kObstacle, the first step's for kStairs, the
// drop edge's otherwise.
NearestObstacle hazard_of(Cue cue, const HazardReport& report, double reach_m) {
  if (cue == Cue::kObstacle) {
    return nearest_obstacle(report.obstacles, reach_m);
  }
  if (cue == Cue::kStairs) {
    return report.staircase.direction == StairDirection::kNone
               ? NearestObstacle{}
               : NearestObstacle{report.staircase.distance_m,
                                 side_of(report.staircase.bearing_deg)};
  }
  return {report.dropoff.distance_m, report.dropoff.side};
}

}  // namespace

std::string_view to_string(FaultKind kind) {
  switch (kind) {
    case FaultKind::kNone:
      return "none";
    case FaultKind::kCannotSee:
      return "cannot-see";
    case FaultKind::kTooDark:
      return "too-dark";
    case FaultKind::kCamera:
      return "camera";
    case FaultKind::kStalled:
      return "stalled";
    case FaultKind::kFrozen:
      return "frozen";
    case FaultKind::kCalibration:
      return "calibration";
  }
  return "none";
}

std::string_view to_string(Notice notice) {
  switch (notice) {
    case Notice::kNone:
      return "none";
    case Notice::kImuLost:
      return "imu-lost";
    case Notice::kAudioLost:
      return "audio-lost";
  }
  return "none";
}

NearestObstacle nearest_obstacle(const ObstacleReport& obstacles, double reach_m) {
  const ObstacleSector* nearest = obstacles.nearest_sector();
  if (nearest == nullptr || nearest->distance_m > reach_m) {
    return {};
  }
  return {nearest->distance_m,
          side_of(0.5 * (nearest->bearing_min_deg + nearest->bearing_max_deg))};
}

std::string_view to_string(Cue cue) {
  switch (cue) {
    case Cue::kNone:
      return "none";
    case Cue::kObstacle:
      return "obstacle";
    case Cue::kStairs:
      return "stairs";
    case Cue::kWarning:
      return "warning";
    case Cue::kDanger:
      return "danger";
    case Cue::kFault:
      return "fault";
  }
  return "none";
}

Arbiter::Arbiter(const ArbiterParams& params) : params_(params) {
  params_.confirm_n = std::clamp(params_.confirm_n, 1, static_cast<int>(kMaxWindow));
  params_.confirm_k = std::clamp(params_.confirm_k, 1, params_.confirm_n);
}

std::optional<CueEvent> Arbiter::update(const HazardReport& report, std::int64_t now_mono_ns) {
  // A frozen camera, or a rig the calibration check cannot vouch for: its frames say nothing
  // of what lies ahead, and the user is told at once why. The fault clears as a stall's does,
  // once confirm_k readable frames of a fresh window say what lies ahead.
  if (report.camera_frozen || report.calibration.state == CalibrationState::kNeedsCheck) {
    last_frame_index_ = report.frame_index;
    last_t_ns_ = report.t_ns;
    const FaultKind kind = report.camera_frozen ? FaultKind::kFrozen : FaultKind::kCalibration;
    if (cue_ == Cue::kFault && fault_ == kind) {
      return std::nullopt;
    }
    return stall_fault(0, now_mono_ns, kind);
  }
  const auto n = static_cast<std::size_t>(params_.confirm_n);
  // A frame darker than dark_grey_level is not read at all: its few grey levels of texture
  // drown in the sensor's noise, and the matcher's disparities there are noise too, which
  // read as drop-offs (LowLight test: a dimmed floor under 3 grey levels of noise was
  // called a danger). Unknown, so the window goes blind and the user is told "too dark".
  const bool dark = report.mean_grey >= 0.0 && report.mean_grey < params_.dark_grey_level;
  const DropOffState state = dark ? DropOffState::kUnknown : report.dropoff.state;
  last_frame_index_ = report.frame_index;
  last_t_ns_ = report.t_ns;
  // An obstacle is seen in a dark frame no better than an edge.
  const bool obstacle =
      !dark && nearest_obstacle(report.obstacles, params_.obstacle_distance_m).distance_m >= 0.0;
  // A single step down is a curb: a drop-off, which the classifier's warning and danger
  // tell; a flight down takes two steps in view.
  // The model runs every n-th frame and the frames between carry it: only fresh models
  // vote, in a window of their own (k of the last n models), so one detection carried over
  // the frames after it is one vote, whatever the model's rate.
  // (The threaded runtime models a frame after its report has gone, so the next report
  // carries it: a model is new when its frame's time is.)
  const StaircaseModel& model = report.staircase;
  const bool fresh = model.t_ns != 0 && model.t_ns != last_model_t_ns_;
  last_model_t_ns_ = model.t_ns;
  const bool stairs = fresh && !dark && model.direction != StairDirection::kNone &&
                      model.distance_m <= params_.stairs_distance_m &&
                      (model.direction != StairDirection::kDown || model.steps >= 2);
  if (fresh) {
    stairs_[models_seen_ % n] = stairs;
    ++models_seen_;
    if (stairs) {
      stairs_seen_ = model;  // what a stairs cue tells, whichever frame decides it
    }
  }
  window_[frames_seen_ % n] = state;
  dark_[frames_seen_ % n] = dark;
  obstacle_[frames_seen_ % n] = obstacle;
  ++frames_seen_;

  int danger = 0, warning_or_worse = 0, readable = 0, dark_unreadable = 0, obstacles = 0,
      staircases = 0;
  for (std::size_t i = 0; i < std::min(models_seen_, n); ++i) {
    staircases += stairs_[i];
  }
  for (std::size_t i = 0; i < std::min(frames_seen_, n); ++i) {
    obstacles += obstacle_[i];
    danger += window_[i] == DropOffState::kDanger;
    warning_or_worse += window_[i] == DropOffState::kDanger || window_[i] == DropOffState::kWarning;
    readable += window_[i] != DropOffState::kUnknown;
    dark_unreadable += window_[i] == DropOffState::kUnknown && dark_[i];
  }
  const int k = params_.confirm_k;
  // Unknown frames do not vote: a hazard is confirmed by k frames of the window, or, while
  // fewer than k frames could be read (depth drops out near real edges, and the window is
  // short at start), by a majority of at least two of those that could.
  const auto confirmed = [&](int votes) {
    return votes >= k || (readable < k && votes >= 2 && 2 * votes > readable);
  };
  // The window is blind while fewer than k of its frames could be read; hold and fault
  // times run on the sensor clock, so a replay decides the same whatever its speed.
  if (readable >= k) {
    blind_since_ns_ = -1;
  } else if (blind_since_ns_ < 0) {
    blind_since_ns_ = report.t_ns;
  }

  // Frames in a row that could be read and call for less than the current cue. A frame
  // whose floor cannot be read never does, whatever stands on it: it cannot tell that an
  // edge told before has gone.
  const Cue frame_calls = state == DropOffState::kDanger    ? Cue::kDanger
                          : state == DropOffState::kWarning ? Cue::kWarning
                          : stairs                          ? Cue::kStairs
                          : obstacle                        ? Cue::kObstacle
                                                            : Cue::kNone;
  const bool calls_for_less = state != DropOffState::kUnknown &&
                              (cue_ == Cue::kFault || urgency(frame_calls) < urgency(cue_));
  clean_run_ = calls_for_less ? clean_run_ + 1 : 0;

  Cue wanted = cue_;
  bool evidence = true;
  if (confirmed(danger)) {
    wanted = Cue::kDanger;
  } else if (confirmed(warning_or_worse)) {
    wanted = Cue::kWarning;
  } else if (readable >= k) {
    wanted = staircases >= k ? Cue::kStairs : obstacles >= k ? Cue::kObstacle : Cue::kNone;
  } else if (static_cast<double>(report.t_ns - blind_since_ns_) >= params_.fault_after_s * 1e9) {
    wanted = Cue::kFault;  // what stands ahead is no news beside a floor it cannot see
  } else if (staircases >= k && urgency(Cue::kStairs) > urgency(cue_)) {
    wanted = Cue::kStairs;  // the image alone may see them ("possible stairs")
  } else if (obstacles >= k && urgency(Cue::kObstacle) > urgency(cue_)) {
    wanted = Cue::kObstacle;  // raised only: a blind window never lowers a drop-off
  } else {
    evidence = false;  // too few readable frames to say anything yet: keep the cue
  }

  if (wanted == cue_) {
    if (evidence) {
      confirmed_ns_ = report.t_ns;
    }
    // A staircase that turns out to go the other way is a new message.
    if (cue_ == Cue::kStairs && fresh && stairs && stairs_seen_.direction != stairs_told_) {
      CueEvent event = change(cue_, report, now_mono_ns, fault_);
      event.retold = true;
      return event;
    }
    return follow_stillness(report, now_mono_ns);
  }
  const bool raise = urgency(wanted) > urgency(cue_);
  if (!raise && !released_ &&
      (static_cast<double>(report.t_ns - confirmed_ns_) < params_.hold_s * 1e9 ||
       clean_run_ < params_.release_m)) {
    return follow_stillness(report, now_mono_ns);
  }
  released_ = false;
  // Blind and mostly dark: the user can do something about that (light, or another way).
  const int unreadable = static_cast<int>(std::min(frames_seen_, n)) - readable;
  const FaultKind kind = wanted != Cue::kFault              ? FaultKind::kNone
                         : 2 * dark_unreadable > unreadable ? FaultKind::kTooDark
                                                            : FaultKind::kCannotSee;
  return change(wanted, report, now_mono_ns, kind);
}

NearestObstacle Arbiter::hazard(const HazardReport& report) const {
  return hazard_of(cue_, report, params_.obstacle_distance_m);
}

std::optional<CueEvent> Arbiter::frames_stopped(std::int64_t silent_ns, std::int64_t now_mono_ns) {
  if (cue_ == Cue::kFault || static_cast<double>(silent_ns) < params_.fault_after_s * 1e9) {
    return std::nullopt;
  }
  return stall_fault(silent_ns, now_mono_ns, FaultKind::kStalled);
}

std::optional<CueEvent> Arbiter::source_lost(std::int64_t silent_ns, std::int64_t now_mono_ns) {
  // A fault already told for another reason becomes the camera's: the cameras going is
  // what the user must hear now, whatever the window said before.
  if (cue_ == Cue::kFault && fault_ == FaultKind::kCamera) {
    return std::nullopt;
  }
  return stall_fault(silent_ns, now_mono_ns, FaultKind::kCamera);
}

CueEvent Arbiter::stall_fault(std::int64_t silent_ns, std::int64_t now_mono_ns, FaultKind kind) {
  // Nothing to see is never a safe floor. What came before the silence no longer counts:
  // recovery needs a fresh window, and nothing holds the fault once it is read.
  frames_seen_ = 0;
  models_seen_ = 0;
  blind_since_ns_ = -1;
  released_ = true;
  HazardReport none;
  none.frame_index = last_frame_index_;
  none.t_ns = last_t_ns_;
  none.t_mono_ns = now_mono_ns - silent_ns;
  none.dropoff.state = DropOffState::kUnknown;
  return change(Cue::kFault, none, now_mono_ns, kind);
}

std::optional<CueEvent> Arbiter::follow_stillness(const HazardReport& report,
                                                  std::int64_t now_mono_ns) {
  // Still: the gait model says so and the edge keeps its distance (a rollator rolls with
  // little pitch, so the gait alone cannot tell; an edge coming nearer always can).
  const double distance = hazard_of(cue_, report, params_.obstacle_distance_m).distance_m;
  const bool still_now =
      report.ground.gait == GaitState::kStill &&
      (still_since_ns_ < 0 || std::abs(distance - still_distance_m_) <= params_.still_distance_m);
  if (!still_now) {
    still_since_ns_ = -1;
  }
  if (report.ground.gait == GaitState::kStill && still_since_ns_ < 0) {
    still_since_ns_ = report.t_ns;
    still_distance_m_ = distance;
  }
  // Quiet once the user has stood still_after_s and the cue has been told for as long (a
  // cue just raised is heard in full first).
  const double after_ns = params_.still_after_s * 1e9;
  const bool quiet = params_.still_after_s > 0.0 &&
                     (cue_ == Cue::kObstacle || cue_ == Cue::kStairs || cue_ == Cue::kWarning ||
                      cue_ == Cue::kDanger) &&
                     still_since_ns_ >= 0 &&
                     static_cast<double>(report.t_ns - still_since_ns_) >= after_ns &&
                     static_cast<double>(report.t_ns - cue_since_ns_) >= after_ns;
  if (quiet == quiet_) {
    return std::nullopt;
  }
  CueEvent event = change(cue_, report, now_mono_ns, fault_);
  quiet_ = event.quiet = quiet;
  return event;
}

CueEvent Arbiter::change(Cue wanted, const HazardReport& report, std::int64_t now_mono_ns,
                         FaultKind fault) {
  CueEvent event;
  event.previous = cue_;
  event.cue = wanted;
  event.fault = fault;
  fault_ = fault;
  event.frame_index = report.frame_index;
  event.t_ns = report.t_ns;
  event.latency_ns = now_mono_ns - report.t_mono_ns;
  const NearestObstacle hazard = hazard_of(wanted, report, params_.obstacle_distance_m);
  event.distance_m = hazard.distance_m;
  event.side = hazard.side;
  if (wanted == Cue::kStairs) {
    event.stairs = stairs_seen_.direction;
    event.steps = stairs_seen_.steps;
    event.distance_m = stairs_seen_.distance_m;
    event.side = side_of(stairs_seen_.bearing_deg);
    stairs_told_ = stairs_seen_.direction;
  }
  if (wanted != cue_) {
    confirmed_ns_ = report.t_ns;
    clean_run_ = 0;
    quiet_ = false;  // a new cue is told in full
    cue_since_ns_ = report.t_ns;
  }
  cue_ = wanted;
  return event;
}

}  // namespace stepguard
