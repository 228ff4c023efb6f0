#include "drivers/labels_csv.h"

#include <fstream>
#include <sstream>

#include "drivers/recording_error.h"

namespace stepguard {

std::vector<FrameLabel> read_labels_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw RecordingError(path + ": cannot open the labels");
  }
  std::vector<FrameLabel> labels;
  std::string line;
  int row = 0;
  while (std::getline(in, line)) {
    ++row;
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
    }
    if (line.empty() || line.front() == '#') {
      continue;
    }
    std::stringstream fields(line);
    std::string t, frame, state, distance;
    std::getline(fields, t, ',');
    std::getline(fields, frame, ',');
    std::getline(fields, state, ',');
    std::getline(fields, distance, ',');
    FrameLabel label;
    const auto where = path + ":" + std::to_string(row) + ": ";
    try {
      std::size_t used = 0;
      label.t_ns = std::stoll(t, &used);
      if (used != t.size()) {
        throw std::invalid_argument(t);
      }
      if (!distance.empty()) {
        label.edge_distance_m = std::stod(distance);
      }
    } catch (const std::exception&) {
      throw RecordingError(where + "expected 'timestamp,frame,label[,edge_distance_m]'");
    }
    if (state == "safe") {
      label.state = DropOffState::kSafe;
    } else if (state == "warning") {
      label.state = DropOffState::kWarning;
    } else if (state == "danger") {
      label.state = DropOffState::kDanger;
    } else {
      throw RecordingError(where + "label '" + state + "' is not safe, warning or danger");
    }
    if (!labels.empty() && label.t_ns <= labels.back().t_ns) {
      throw RecordingError(where + "timestamp does not increase");
    }
    labels.push_back(label);
  }
  return labels;
}

}  // namespace stepguard
