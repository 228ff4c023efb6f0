#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace stepguard {

// One row of a TUM RGB-D index (depth.txt or rgb.txt): "timestamp filename".
struct TumRow {
  std::int64_t t_ns = 0;
  std::string path;  // full path of the image
  int line = 0;      // 1-based line in the index, for error messages
};

// A TUM RGB-D index file. Rows that cannot be used (malformed, timestamp not increasing)
// are reported in problems, not silently kept.
struct TumIndex {
  std::string txt_path;
  std::vector<TumRow> rows;
  std::vector<std::string> problems;  // "FILE:LINE: what is wrong", one per rejected row
};

// Reads SEQUENCE/NAME (depth.txt, rgb.txt): '#' comment lines, then "seconds path" rows
// with the path relative to the sequence (https://cvg.cit.tum.de/data/datasets/rgbd-dataset/
// file_formats). Throws RecordingError when the file cannot be opened.
TumIndex read_tum_index(const std::string& sequence_dir, const std::string& name);

// "1305031102.175304" as nanoseconds, exactly (up to nine decimals); false if it is not a
// non-negative decimal number of seconds.
bool parse_tum_seconds(std::string_view text, std::int64_t& t_ns);

// For each of `rows`' timestamps, the index of the nearest of `candidates` within
// tolerance_ns, or -1 (TUM's associate.py: each frame its nearest partner).
std::vector<int> associate_nearest(const std::vector<TumRow>& rows,
                                   const std::vector<TumRow>& candidates,
                                   std::int64_t tolerance_ns);

}  // namespace stepguard
