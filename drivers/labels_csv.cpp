#include "drivers/labels_csv.h"

#include "drivers/csv_rows.h"
#include "drivers/recording_error.h"

namespace stepguard {

std::vector<FrameLabel> read_labels_csv(const std::string& path) {
  std::vector<FrameLabel> labels;
  for_each_csv_row(path, "the labels", [&](int row, const std::vector<std::string_view>& fields) {
    const auto where = path + ":" + std::to_string(row) + ": ";
    FrameLabel label;
    if (fields.size() < 3 || !parse_field(fields[0], label.t_ns) ||
        (fields.size() > 3 && !fields[3].empty() &&
         !parse_field(fields[3], label.edge_distance_m))) {
      throw RecordingError(where + "expected 'timestamp,frame,label[,edge_distance_m]'");
    }
    const std::string_view state = fields[2];
    if (state == "safe") {
      label.state = DropOffState::kSafe;
    } else if (state == "warning") {
      label.state = DropOffState::kWarning;
    } else if (state == "danger") {
      label.state = DropOffState::kDanger;
    } else {
      throw RecordingError(where + "label '" + std::string(state) +
                           "' is not safe, warning or danger");
    }
    if (!labels.empty() && label.t_ns <= labels.back().t_ns) {
      throw RecordingError(where + "timestamp does not increase");
    }
    labels.push_back(label);
  });
  return labels;
}

}  // namespace stepguard
