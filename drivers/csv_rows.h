#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace stepguard {

// Calls on_row for each data row of a comma-separated file, with its 1-based line number
// and its fields (trimmed of blanks; "\r" line ends accepted). Blank lines and lines
// starting with '#' (EuRoC's headers) are skipped, and so is a UTF-8 byte order mark.
// Throws RecordingError "PATH: cannot open <what>: why" when the file cannot be read: it
// must be a regular file of at most kMaxIndexBytes (drivers/file_io.h).
void for_each_csv_row(
    const std::string& path, const std::string& what,
    const std::function<void(int line, const std::vector<std::string_view>& fields)>& on_row);

// Whole-field number parsing: false unless every character of the field was used.
bool parse_field(std::string_view field, std::int64_t& value);
bool parse_field(std::string_view field, double& value);

}  // namespace stepguard
