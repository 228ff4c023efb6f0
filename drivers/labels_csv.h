#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/hazards/hazard_report.h"

namespace stepguard {

// One labelled frame of a recording: what a sighted observer says about it.
struct FrameLabel {
  std::int64_t t_ns = 0;
  DropOffState state = DropOffState::kSafe;  // safe, warning or danger
  double edge_distance_m = -1.0;             // -1 when not given or no edge ahead
};

// Reads labels.csv beside a recording's mav0/ ("#timestamp [ns],frame,label[,edge_distance_m]"
// rows, label one of safe, warning, danger). Throws RecordingError naming the file and row
// of the first malformed line.
std::vector<FrameLabel> read_labels_csv(const std::string& path);

}  // namespace stepguard
