#include "drivers/tum_index.h"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <sstream>

#include "drivers/file_io.h"
#include "drivers/recording_error.h"

namespace stepguard {

bool parse_tum_seconds(std::string_view text, std::int64_t& t_ns) {
  const std::size_t dot = text.find('.');
  const std::string_view whole = text.substr(0, dot);
  const std::string_view fraction =
      dot == std::string_view::npos ? std::string_view{} : text.substr(dot + 1);
  if (whole.empty() || fraction.size() > 9 || (dot != std::string_view::npos && fraction.empty())) {
    return false;
  }
  std::int64_t seconds = 0;
  const auto [end, error] = std::from_chars(whole.data(), whole.data() + whole.size(), seconds);
  if (error != std::errc{} || end != whole.data() + whole.size() || seconds < 0 ||
      seconds > 9'000'000'000) {
    return false;
  }
  std::int64_t nanoseconds = 0;
  for (std::size_t i = 0; i < 9; ++i) {
    int digit = 0;
    if (i < fraction.size()) {
      if (fraction[i] < '0' || fraction[i] > '9') {
        return false;
      }
      digit = fraction[i] - '0';
    }
    nanoseconds = nanoseconds * 10 + digit;
  }
  t_ns = seconds * 1'000'000'000 + nanoseconds;
  return true;
}

TumIndex read_tum_index(const std::string& sequence_dir, const std::string& name) {
  TumIndex index;
  index.txt_path = sequence_dir + "/" + name;
  std::string text;
  std::string error;
  if (!read_regular_file(index.txt_path, kMaxIndexBytes, text, error)) {
    throw RecordingError(index.txt_path + ": cannot open the TUM RGB-D index: " + error);
  }
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
    }
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') {
      continue;
    }
    const std::string where = index.txt_path + ":" + std::to_string(number) + ": ";
    std::istringstream fields(line);
    std::string stamp, file, extra;
    fields >> stamp >> file;
    if (file.empty() || (fields >> extra)) {
      index.problems.push_back(where + "expected 'timestamp filename'");
      continue;
    }
    if (std::any_of(file.begin(), file.end(),
                    [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; })) {
      index.problems.push_back(where + "the file name holds a control character");
      continue;
    }
    std::int64_t t_ns = 0;
    if (!parse_tum_seconds(stamp, t_ns)) {
      index.problems.push_back(where + "timestamp '" + stamp + "' is not a number of seconds");
      continue;
    }
    if (!index.rows.empty() && t_ns <= index.rows.back().t_ns) {
      index.problems.push_back(where + "timestamp " + stamp + " does not increase (line " +
                               std::to_string(index.rows.back().line) + " is as late)");
      continue;
    }
    index.rows.push_back({t_ns, sequence_dir + "/" + file, number});
  }
  return index;
}

std::vector<int> associate_nearest(const std::vector<TumRow>& rows,
                                   const std::vector<TumRow>& candidates,
                                   std::int64_t tolerance_ns) {
  std::vector<int> partner(rows.size(), -1);
  std::size_t c = 0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::int64_t t = rows[r].t_ns;
    // Both are sorted: walk the candidates forward to the first not before t.
    while (c < candidates.size() && candidates[c].t_ns < t) {
      ++c;
    }
    std::int64_t best = tolerance_ns + 1;
    for (std::size_t k : {c, c - 1}) {
      if (k < candidates.size()) {
        const std::int64_t gap = std::abs(candidates[k].t_ns - t);
        if (gap < best) {
          best = gap;
          partner[r] = static_cast<int>(k);
        }
      }
    }
  }
  return partner;
}

}  // namespace stepguard
