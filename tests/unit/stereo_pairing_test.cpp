#include "pipeline/runtime/stereo_pairing.h"

#include <gtest/gtest.h>

namespace stepguard::stereo_pairing_test {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(StereoPairing, SynchronisedStreamsPairOneToOne) {
  const std::vector<std::int64_t> t{0, 50 * kMs, 100 * kMs, 150 * kMs};
  const StereoPairing p = pair_by_timestamp(t, t, 2 * kMs);
  ASSERT_EQ(p.pairs.size(), 4U);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(p.pairs[i].left, i);
    EXPECT_EQ(p.pairs[i].right, i);
  }
  EXPECT_TRUE(p.unpaired_left.empty());
  EXPECT_TRUE(p.unpaired_right.empty());
}

TEST(StereoPairing, JitterWithinToleranceStillPairs) {
  const std::vector<std::int64_t> left{0, 50 * kMs, 100 * kMs};
  const std::vector<std::int64_t> right{1 * kMs, 49 * kMs, 101 * kMs};
  const StereoPairing p = pair_by_timestamp(left, right, 2 * kMs);
  EXPECT_EQ(p.pairs.size(), 3U);
  EXPECT_TRUE(p.unpaired_left.empty());
}

TEST(StereoPairing, MissingRightFrameLeavesItsLeftUnpaired) {
  const std::vector<std::int64_t> left{0, 50 * kMs, 100 * kMs, 150 * kMs};
  const std::vector<std::int64_t> right{0, 100 * kMs, 150 * kMs};
  const StereoPairing p = pair_by_timestamp(left, right, 2 * kMs);
  ASSERT_EQ(p.pairs.size(), 3U);
  ASSERT_EQ(p.unpaired_left.size(), 1U);
  EXPECT_EQ(p.unpaired_left[0], 1U);
  EXPECT_EQ(p.pairs[1].left, 2U);
  EXPECT_EQ(p.pairs[1].right, 1U);
  EXPECT_TRUE(p.unpaired_right.empty());
}

TEST(StereoPairing, FramesBeyondToleranceAreNotMatchedToNeighbours) {
  const std::vector<std::int64_t> left{0, 50 * kMs, 100 * kMs};
  const std::vector<std::int64_t> right{0, 60 * kMs, 100 * kMs, 130 * kMs};
  const StereoPairing p = pair_by_timestamp(left, right, 2 * kMs);
  EXPECT_EQ(p.pairs.size(), 2U);
  ASSERT_EQ(p.unpaired_left.size(), 1U);
  EXPECT_EQ(p.unpaired_left[0], 1U);
  ASSERT_EQ(p.unpaired_right.size(), 2U);
  EXPECT_EQ(p.unpaired_right[0], 1U);
  EXPECT_EQ(p.unpaired_right[1], 3U);
}

TEST(StereoPairing, NearestOfTwoCandidatesWins) {
  const std::vector<std::int64_t> left{10 * kMs};
  const std::vector<std::int64_t> right{7 * kMs, 9 * kMs, 14 * kMs};
  const StereoPairing p = pair_by_timestamp(left, right, 5 * kMs);
  ASSERT_EQ(p.pairs.size(), 1U);
  EXPECT_EQ(p.pairs[0].right, 1U);
  EXPECT_EQ(p.unpaired_right.size(), 2U);
}

}  // namespace
}  // namespace stepguard::stereo_pairing_test
