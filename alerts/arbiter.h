#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "alerts/arbiter_params.h"
#include "alerts/cue.h"
#include "pipeline/hazard_report.h"

namespace stepguard {

// Decides from per-frame drop-off states what the user is told, and when that changes.
//
// A cue is raised once confirm_k of the last confirm_n frames call for it or for something
// more urgent, so one noisy frame neither raises a danger nor, because a raised cue is held
// for hold_s after it was last confirmed, clears one. Frames without readable depth
// (unknown) for fault_after_s raise a fault, which a confirmed known state clears.
//
// Pure logic over the time passed in: tests drive the clock.
class Arbiter {
 public:
  explicit Arbiter(const ArbiterParams& params);

  // Feeds one frame's report, decided at now_mono_ns; returns the new cue when it changed.
  std::optional<CueEvent> update(const HazardReport& report, std::int64_t now_mono_ns);

  Cue cue() const { return cue_; }

 private:
  static constexpr std::size_t kMaxWindow = 32;

  ArbiterParams params_;
  std::array<DropOffState, kMaxWindow> window_{};
  std::size_t frames_seen_ = 0;
  Cue cue_ = Cue::kNone;
  std::int64_t confirmed_ns_ = 0;    // when the current cue was last confirmed
  std::int64_t last_known_ns_ = -1;  // sensor time of the last frame with readable depth
  std::int64_t first_t_ns_ = 0;
};

}  // namespace stepguard
