#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace stepguard {

// Which left and right frames form a stereo pair.
struct StereoPairing {
  struct Pair {
    std::size_t left = 0;   // index into the left timestamps
    std::size_t right = 0;  // index into the right timestamps
  };
  std::vector<Pair> pairs;
  std::vector<std::size_t> unpaired_left;
  std::vector<std::size_t> unpaired_right;
};

// Pairs two increasing timestamp lists: each left frame takes the nearest right frame
// within tolerance_ns that no earlier left frame took, in one merge pass. Synchronised
// cameras share timestamps; the tolerance absorbs trigger jitter, and anything beyond it is
// reported unpaired rather than matched to a neighbour from another instant.
StereoPairing pair_by_timestamp(std::span<const std::int64_t> left_ns,
                                std::span<const std::int64_t> right_ns, std::int64_t tolerance_ns);

}  // namespace stepguard
