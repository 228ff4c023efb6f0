#include "alerts/arbiter.h"

#include <algorithm>

namespace stepguard {

namespace {

// Urgency order for raising: a confirmed danger preempts a fault (it is evidence of a real
// edge), and a fault preempts a warning (the device cannot see what lies ahead).
int urgency(Cue cue) {
  switch (cue) {
    case Cue::kNone:
      return 0;
    case Cue::kWarning:
      return 1;
    case Cue::kFault:
      return 2;
    case Cue::kDanger:
      return 3;
  }
  return 0;
}

}  // namespace

std::string_view to_string(Cue cue) {
  switch (cue) {
    case Cue::kNone:
      return "none";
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
  const auto n = static_cast<std::size_t>(params_.confirm_n);
  const DropOffState state = report.dropoff.state;
  window_[frames_seen_ % n] = state;
  if (frames_seen_ == 0) {
    first_t_ns_ = report.t_ns;
  }
  ++frames_seen_;
  if (state != DropOffState::kUnknown) {
    last_known_ns_ = report.t_ns;
  }

  int danger = 0, warning_or_worse = 0, known = 0;
  for (std::size_t i = 0; i < std::min(frames_seen_, n); ++i) {
    danger += window_[i] == DropOffState::kDanger;
    warning_or_worse += window_[i] == DropOffState::kDanger || window_[i] == DropOffState::kWarning;
    known += window_[i] != DropOffState::kUnknown;
  }
  // Hold and fault times run on the sensor clock, so a replay decides the same whatever its
  // speed.
  const std::int64_t blind_ns = report.t_ns - (last_known_ns_ >= 0 ? last_known_ns_ : first_t_ns_);
  const int k = params_.confirm_k;
  Cue wanted = cue_;
  if (danger >= k) {
    wanted = Cue::kDanger;
  } else if (warning_or_worse >= k) {
    wanted = Cue::kWarning;
  } else if (static_cast<double>(blind_ns) >= params_.fault_after_s * 1e9) {
    wanted = Cue::kFault;
  } else if (known >= k) {
    wanted = Cue::kNone;
  }

  if (wanted == cue_) {
    confirmed_ns_ = report.t_ns;
    return std::nullopt;
  }
  const bool raise = urgency(wanted) > urgency(cue_);
  if (!raise && static_cast<double>(report.t_ns - confirmed_ns_) < params_.hold_s * 1e9) {
    return std::nullopt;
  }
  CueEvent event;
  event.previous = cue_;
  event.cue = wanted;
  event.frame_index = report.frame_index;
  event.t_ns = report.t_ns;
  event.latency_ns = now_mono_ns - report.t_mono_ns;
  event.distance_m = report.dropoff.distance_m;
  event.side = report.dropoff.side;
  cue_ = wanted;
  confirmed_ns_ = report.t_ns;
  return event;
}

}  // namespace stepguard
