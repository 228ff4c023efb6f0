#pragma once

#include <cstdint>

#include "pipeline/hazards/hazard_report.h"

namespace stepguard {

// Receives each frame's hazard report on the alert thread, in frame order. The arbiter,
// the per-frame JSON log and tests are sinks.
class ReportSink {
 public:
  virtual ~ReportSink() = default;

  virtual void on_report(const HazardReport& report) = 0;

  // Called on the alert thread when no report has come for a while (about every 100 ms
  // of silence), so a stalled pipeline can still be told to the user.
  virtual void on_idle(std::int64_t /*now_mono_ns*/) {}
};

}  // namespace stepguard
