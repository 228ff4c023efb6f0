#pragma once

#include <string>
#include <vector>

#include "config/config.h"
#include "daemon/tools/eval_report.h"

namespace stepguard {

// The resolution study's results: a row per working resolution and, for the report's
// curves, each resolution's labelled frames.
struct ResolutionStudy {
  std::vector<ResolutionRow> rows;
  std::vector<ReportCurveSet> curve_sets;  // named "WxH"
};

// The paper's resolution study (section 5.2, figures 8-10): the same scenes at each
// "WxH" working resolution, printed as a table of pooled measures and per-frame cost
// (match + perceive, one thread), and written as JSON to json_path ("-" = stdout) unless
// it is empty. Throws std::invalid_argument for a malformed resolution or an unwritable
// JSON path.
ResolutionStudy run_resolution_study(const Config& config, const std::vector<std::string>& dirs,
                                     const std::vector<std::string>& resolutions,
                                     const std::string& json_path);

}  // namespace stepguard
