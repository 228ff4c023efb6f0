#include "drivers/csv_rows.h"

#include <charconv>

#include "drivers/file_io.h"
#include "drivers/recording_error.h"

namespace stepguard {

namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) {
    return {};
  }
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

template <typename T>
bool parse_whole(std::string_view field, T& value) {
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  return !field.empty() && ec == std::errc() && end == field.data() + field.size();
}

}  // namespace

void for_each_csv_row(
    const std::string& path, const std::string& what,
    const std::function<void(int line, const std::vector<std::string_view>& fields)>& on_row) {
  std::string text;
  std::string error;
  if (!read_regular_file(path, kMaxIndexBytes, text, error)) {
    throw RecordingError(path + ": cannot open " + what + ": " + error);
  }
  std::string_view rest = text;
  if (rest.starts_with("\xEF\xBB\xBF")) {  // a UTF-8 byte order mark, as some editors write
    rest.remove_prefix(3);
  }
  std::vector<std::string_view> fields;
  int line = 0;
  while (!rest.empty()) {
    const std::size_t end = rest.find('\n');
    const std::string_view raw = rest.substr(0, end);
    rest.remove_prefix(end == std::string_view::npos ? rest.size() : end + 1);
    ++line;
    const std::string_view row = trim(raw);
    if (row.empty() || row.front() == '#') {
      continue;
    }
    fields.clear();
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = row.find(',', start);
      fields.push_back(trim(row.substr(start, comma - start)));
      if (comma == std::string_view::npos) {
        break;
      }
      start = comma + 1;
    }
    on_row(line, fields);
  }
}

bool parse_field(std::string_view field, std::int64_t& value) {
  return parse_whole(field, value);
}

bool parse_field(std::string_view field, double& value) {
  return parse_whole(field, value);
}

}  // namespace stepguard
