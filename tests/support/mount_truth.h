#pragma once

#include <cstdint>
#include <filesystem>
#include <map>

#include "pipeline/geometry/mount.h"

namespace stepguard::testing {

// A generated walk's ground_truth/mount.csv: the rig's true pose over the floor at each
// frame's timestamp (what ground tracking should find).
std::map<std::int64_t, Mount> read_true_mounts(const std::filesystem::path& walk);

}  // namespace stepguard::testing
