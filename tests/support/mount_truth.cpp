#include "tests/support/mount_truth.h"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace stepguard::testing {

std::map<std::int64_t, Mount> read_true_mounts(const std::filesystem::path& walk) {
  const std::filesystem::path path = walk / "ground_truth" / "mount.csv";
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error(path.string() + ": cannot open the walk's true mounts");
  }
  std::map<std::int64_t, Mount> mounts;
  for (std::string row; std::getline(in, row);) {
    if (row.empty() || row[0] == '#') {
      continue;
    }
    std::istringstream cells(row);
    std::int64_t t = 0;
    Mount m;
    char comma = 0;
    cells >> t >> comma >> m.camera_height_m >> comma >> m.tilt_deg >> comma >> m.roll_deg;
    mounts[t] = m;
  }
  return mounts;
}

}  // namespace stepguard::testing
