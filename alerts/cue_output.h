#pragma once

#include <cstdint>

#include "alerts/cue.h"

namespace stepguard {

// What the user feels or hears a cue through (the audio player, the motors). Both calls
// come from the alert thread and must return at once.
class CueOutput {
 public:
  virtual ~CueOutput() = default;

  // The cue changed at now_mono_ns.
  virtual void on_cue(const CueEvent& event, std::int64_t now_mono_ns) = 0;
  // The current hazard's distance and side, each frame that has one.
  virtual void on_hazard(double distance_m, Side side) = 0;
  // A device is lost while the cameras still see (alerts/device_notices.h says when): told
  // once, while no cue is on; an output that cannot tell it ignores it.
  virtual void on_notice(Notice notice, std::int64_t now_mono_ns) = 0;
};

}  // namespace stepguard
