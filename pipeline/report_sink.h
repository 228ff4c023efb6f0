#pragma once

#include "pipeline/hazard_report.h"

namespace stepguard {

// Receives each frame's hazard report on the alert thread, in frame order. The arbiter,
// the per-frame JSON log and tests are sinks.
class ReportSink {
 public:
  virtual ~ReportSink() = default;

  virtual void on_report(const HazardReport& report) = 0;
};

}  // namespace stepguard
