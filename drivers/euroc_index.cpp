#include "drivers/euroc_index.h"

#include <charconv>
#include <fstream>
#include <string_view>

#include "drivers/recording_error.h"

namespace stepguard {

namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) {
    return {};
  }
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

}  // namespace

EurocImageIndex read_euroc_image_index(const std::string& camera_dir) {
  EurocImageIndex index;
  index.csv_path = camera_dir + "/data.csv";
  std::ifstream in(index.csv_path);
  if (!in) {
    throw RecordingError(index.csv_path + ": cannot open the camera's image index");
  }
  std::string line;
  int row = 0;
  while (std::getline(in, line)) {
    ++row;
    const std::string_view text = trim(line);
    if (text.empty() || text.front() == '#') {
      continue;
    }
    const auto where = index.csv_path + ":" + std::to_string(row) + ": ";
    const auto comma = text.find(',');
    if (comma == std::string_view::npos) {
      index.problems.push_back(where + "expected 'timestamp,filename'");
      continue;
    }
    const std::string_view stamp = trim(text.substr(0, comma));
    const std::string_view name = trim(text.substr(comma + 1));
    std::int64_t t_ns = 0;
    const auto [end, ec] = std::from_chars(stamp.data(), stamp.data() + stamp.size(), t_ns);
    if (ec != std::errc() || end != stamp.data() + stamp.size() || t_ns < 0) {
      index.problems.push_back(where + "timestamp '" + std::string(stamp) +
                               "' is not a count of nanoseconds");
      continue;
    }
    if (name.empty()) {
      index.problems.push_back(where + "no file name");
      continue;
    }
    if (!index.rows.empty() && t_ns <= index.rows.back().t_ns) {
      index.problems.push_back(where + "timestamp " + std::to_string(t_ns) +
                               " does not increase (previous row " +
                               std::to_string(index.rows.back().row) + " has " +
                               std::to_string(index.rows.back().t_ns) + ")");
      continue;
    }
    index.rows.push_back({t_ns, camera_dir + "/data/" + std::string(name), row});
  }
  return index;
}

}  // namespace stepguard
