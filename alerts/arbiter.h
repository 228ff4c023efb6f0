#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "alerts/arbiter_params.h"
#include "alerts/cue.h"
#include "pipeline/hazards/hazard_report.h"

namespace stepguard {

// Decides from per-frame drop-off states and obstacles what the user is told, and when
// that changes. Obstacles within obstacle_distance_m are confirmed by the same k of n and
// told below both drop-off cues, and below a fault.
//
// A cue is raised once confirm_k of the last confirm_n frames call for it or for something
// more urgent; frames without readable depth (unknown) do not vote, so when depth drops out
// a majority of at least two readable frames confirms too. One noisy frame neither raises a
// danger nor, because a cue is held for hold_s after it was last confirmed by evidence
// and lowered only after release_m readable frames in a row call for less, clears one. A window
// with fewer than confirm_k readable frames for fault_after_s raises a fault ("cannot see"), and so
// does a pipeline that stops delivering frames; a fault clears once confirm_k readable frames say
// what lies ahead. Each fault says why (FaultKind): a blind window whose frames were mostly
// dark is "too dark", otherwise "cannot see"; cameras the source reports gone, and frames
// that stop, have kinds of their own. A user standing still before an obstacle, stairs, a warning
// or a danger already told (the gait model says still, and the edge stays within still_distance_m
// for still_after_s) is not told it again and again: the cue turns quiet until they move or it
// changes. A fault is never quiet.
//
// Pure logic over the time passed in: tests drive the clock.
class Arbiter {
 public:
  explicit Arbiter(const ArbiterParams& params);

  // Feeds one frame's report, decided at now_mono_ns; returns the new cue when it changed.
  std::optional<CueEvent> update(const HazardReport& report, std::int64_t now_mono_ns);

  // No report has arrived for silent_ns (a stalled stage, a camera gone): raises the fault
  // once the silence reaches fault_after_s.
  std::optional<CueEvent> frames_stopped(std::int64_t silent_ns, std::int64_t now_mono_ns);

  // The source says its cameras are gone (a device unplugged, failing, or silent past its
  // own timeout): the fault is raised at once, without waiting for fault_after_s, and
  // clears as a stall fault does, once confirm_k readable frames say what lies ahead.
  std::optional<CueEvent> source_lost(std::int64_t silent_ns, std::int64_t now_mono_ns);

  Cue cue() const { return cue_; }
  double obstacle_distance_m() const { return params_.obstacle_distance_m; }
  // The hazard the current cue tells in a report (distance -1 when it has none).
  NearestObstacle hazard(const HazardReport& report) const;
  FaultKind fault() const { return fault_; }
  bool quiet() const { return quiet_; }

 private:
  static constexpr std::size_t kMaxWindow = 32;

  CueEvent change(Cue wanted, const HazardReport& report, std::int64_t now_mono_ns,
                  FaultKind fault);
  CueEvent stall_fault(std::int64_t silent_ns, std::int64_t now_mono_ns, FaultKind kind);
  // Follows standing still; returns the quiet change it makes, if any.
  std::optional<CueEvent> follow_stillness(const HazardReport& report, std::int64_t now_mono_ns);

  ArbiterParams params_;
  std::array<DropOffState, kMaxWindow> window_{};
  std::array<bool, kMaxWindow> dark_{};      // per frame of the window: below dark_grey_level
  std::array<bool, kMaxWindow> obstacle_{};  // ... an obstacle within obstacle_distance_m
  std::array<bool, kMaxWindow> stairs_{};    // per fresh staircase model: stairs within reach
  std::size_t models_seen_ = 0;              // fresh staircase models seen
  std::int64_t last_model_t_ns_ = 0;         // frame time of the last staircase model seen
  StaircaseModel stairs_seen_;               // the last model that voted for stairs
  StairDirection stairs_told_ = StairDirection::kNone;  // what the stairs cue last said
  std::size_t frames_seen_ = 0;
  Cue cue_ = Cue::kNone;
  FaultKind fault_ = FaultKind::kNone;  // why, while cue_ is kFault
  std::int64_t confirmed_ns_ = 0;       // sensor time the current cue was last confirmed
  std::int64_t blind_since_ns_ = -1;    // sensor time the window became blind, -1 when not
  bool released_ = false;               // a stall fault: released without a hold time
  int clean_run_ = 0;                   // readable frames in a row calling for less than cue_
  std::uint64_t last_frame_index_ = 0;
  std::int64_t last_t_ns_ = 0;
  bool quiet_ = false;
  std::int64_t cue_since_ns_ = 0;     // sensor time the current cue was raised
  std::int64_t still_since_ns_ = -1;  // sensor time the user began standing still, -1 moving
  double still_distance_m_ = -1.0;    // the edge's distance when they did
};

}  // namespace stepguard
