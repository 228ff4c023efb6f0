#include "pipeline/runtime/stereo_pairing.h"

#include <cstdlib>

namespace stepguard {

StereoPairing pair_by_timestamp(std::span<const std::int64_t> left_ns,
                                std::span<const std::int64_t> right_ns, std::int64_t tolerance_ns) {
  StereoPairing result;
  std::size_t r = 0;
  const auto distance = [&](std::size_t i, std::int64_t t) { return std::llabs(right_ns[i] - t); };
  for (std::size_t l = 0; l < left_ns.size(); ++l) {
    const std::int64_t t = left_ns[l];
    // A right frame with a nearer successor is before t, so no later left frame wants it.
    while (r + 1 < right_ns.size() && distance(r + 1, t) <= distance(r, t)) {
      result.unpaired_right.push_back(r++);
    }
    if (r < right_ns.size() && distance(r, t) <= tolerance_ns) {
      result.pairs.push_back({l, r++});
    } else {
      if (r < right_ns.size() && right_ns[r] < t) {
        result.unpaired_right.push_back(r++);
      }
      result.unpaired_left.push_back(l);
    }
  }
  while (r < right_ns.size()) {
    result.unpaired_right.push_back(r++);
  }
  return result;
}

}  // namespace stepguard
