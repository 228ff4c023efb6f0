#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace stepguard {

// One row of an EuRoC/ASL camera index (mav0/camN/data.csv).
struct EurocImageRow {
  std::int64_t t_ns = 0;
  std::string path;  // full path of the image file
  int row = 0;       // 1-based line number in data.csv, for error messages
};

// A camera's image index. Rows that cannot be used (malformed, timestamp not increasing)
// are reported in problems rather than silently kept.
struct EurocImageIndex {
  std::string csv_path;
  std::vector<EurocImageRow> rows;
  std::vector<std::string> problems;  // "FILE:ROW: what is wrong", one per rejected row
};

// Reads mav0/camN/data.csv ("#timestamp [ns],filename" rows; images in data/ beside it).
// Throws RecordingError when the file cannot be opened.
EurocImageIndex read_euroc_image_index(const std::string& camera_dir);

}  // namespace stepguard
