#pragma once

#include <cstdint>
#include <string_view>

#include "pipeline/hazard_report.h"

namespace stepguard {

// What the user is being told, in rising urgency. kFault is a device that cannot see: it
// must never feel like a safe floor.
enum class Cue : std::uint8_t { kNone, kWarning, kDanger, kFault };

std::string_view to_string(Cue cue);

// A change of cue, with the frame that caused it.
struct CueEvent {
  Cue cue = Cue::kNone;
  Cue previous = Cue::kNone;
  std::uint64_t frame_index = 0;
  std::int64_t t_ns = 0;        // sensor timestamp of the deciding frame
  std::int64_t latency_ns = 0;  // from that frame's capture to the decision
  double distance_m = -1.0;     // of the drop edge, when known
  Side side = Side::kNone;
};

}  // namespace stepguard
