#pragma once

#include <cstdint>

namespace stepguard {

// What to do with the newest left and right frames two free-running cameras delivered.
enum class LivePairing : std::uint8_t {
  kPair,       // within tolerance: one instant, deliver them together
  kDropLeft,   // the left frame is older than any right frame it could pair with: drop it
  kDropRight,  // the same for the right frame
};

// Pairs live frames as pair_by_timestamp() pairs recorded ones: two frames are one instant
// when their timestamps are within tolerance_ns. Otherwise the older frame can never pair
// (every later frame of the other camera is newer still) and is dropped, counted as
// unpaired, while the newer one waits for its partner.
constexpr LivePairing pair_live(std::int64_t left_ns, std::int64_t right_ns,
                                std::int64_t tolerance_ns) {
  const std::int64_t gap = left_ns - right_ns;
  if (gap <= tolerance_ns && -gap <= tolerance_ns) {
    return LivePairing::kPair;
  }
  return gap < 0 ? LivePairing::kDropLeft : LivePairing::kDropRight;
}

}  // namespace stepguard
