#include "drivers/euroc_index.h"

#include "drivers/csv_rows.h"

namespace stepguard {

EurocImageIndex read_euroc_image_index(const std::string& camera_dir) {
  EurocImageIndex index;
  index.csv_path = camera_dir + "/data.csv";
  for_each_csv_row(
      index.csv_path, "the camera's image index",
      [&](int row, const std::vector<std::string_view>& fields) {
        const auto where = index.csv_path + ":" + std::to_string(row) + ": ";
        if (fields.size() != 2) {
          index.problems.push_back(where + "expected 'timestamp,filename'");
          return;
        }
        std::int64_t t_ns = 0;
        if (!parse_field(fields[0], t_ns) || t_ns < 0) {
          index.problems.push_back(where + "timestamp '" + std::string(fields[0]) +
                                   "' is not a count of nanoseconds");
          return;
        }
        if (fields[1].empty()) {
          index.problems.push_back(where + "no file name");
          return;
        }
        // A NUL would cut every message that names the file, and the path the OS is given.
        for (const char c : fields[1]) {
          if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
            index.problems.push_back(where + "the file name holds a control character (byte " +
                                     std::to_string(static_cast<unsigned char>(c)) + ")");
            return;
          }
        }
        if (!index.rows.empty() && t_ns <= index.rows.back().t_ns) {
          index.problems.push_back(where + "timestamp " + std::to_string(t_ns) +
                                   " does not increase (previous row " +
                                   std::to_string(index.rows.back().row) + " has " +
                                   std::to_string(index.rows.back().t_ns) + ")");
          return;
        }
        index.rows.push_back({t_ns, camera_dir + "/data/" + std::string(fields[1]), row});
      });
  return index;
}

}  // namespace stepguard
