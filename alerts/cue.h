#pragma once

#include <cstdint>
#include <string_view>

#include "pipeline/hazard_report.h"

namespace stepguard {

// What the user is being told, in rising urgency. kFault is a device that cannot see: it
// must never feel like a safe floor.
enum class Cue : std::uint8_t { kNone, kWarning, kDanger, kFault };

std::string_view to_string(Cue cue);

// A change of cue, with the frame that caused it. A change of quiet alone keeps the cue
// (cue == previous): the user stood still before the hazard (quiet: told, not repeated), or
// moved again (the cue is repeated as before).
struct CueEvent {
  Cue cue = Cue::kNone;
  Cue previous = Cue::kNone;
  bool quiet = false;
  std::uint64_t frame_index = 0;
  std::int64_t t_ns = 0;        // sensor timestamp of the deciding frame
  std::int64_t latency_ns = 0;  // from that frame's capture to the decision
  double distance_m = -1.0;     // of the drop edge, when known
  Side side = Side::kNone;
};

}  // namespace stepguard
