#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "daemon/tools/labelled_replay.h"
#include "pipeline/hazards/hazard_report.h"

namespace stepguard {

// A frame the classifier got wrong, with a thumbnail that shows why.
struct WorstFrame {
  std::string scene;
  std::int64_t t_ns = 0;
  DropOffState label = DropOffState::kSafe;
  DropOffState decided = DropOffState::kSafe;
  double severity = 0.0;           // error_severity() plus how confidently wrong, below 1
  double lower_share_below = 0.0;  // Algorithm 1's share below T_Gl in the lower band
  double upper_share_below = 0.0;  // and below T_Gu in the upper band
  std::vector<unsigned char> png;  // rectified left, disparity over it, bands, decision
};

// How bad a wrong decision is for the person walking, 0 for a right one: a missed
// drop-off reported as safe floor is the worst (a fall), then a false danger on safe floor
// (the alarm that gets the device switched off) and a drop-off the view could not read,
// then a late or early warning, then a safe or warning floor not read.
double error_severity(DropOffState label, DropOffState decided);

// Keeps the worst wrong frames of an evaluation, worst first, at most one per event: of
// wrong frames of one scene less than `event_gap_ns` apart only the worst is kept, so a
// miss that lasts a second shows once. A thumbnail is drawn only for a frame that enters.
class WorstFrames {
 public:
  explicit WorstFrames(std::size_t capacity, std::int64_t event_gap_ns = 1'000'000'000);

  void offer(const std::string& scene, const LabelledFrame& frame);

  const std::vector<WorstFrame>& frames() const { return frames_; }

 private:
  std::size_t capacity_;
  std::int64_t event_gap_ns_;
  std::vector<WorstFrame> frames_;  // worst first
};

}  // namespace stepguard
