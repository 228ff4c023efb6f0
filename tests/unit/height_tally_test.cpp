#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "pipeline/hazards/height_tally.h"

namespace stepguard::height_tally_test {
namespace {

// The documented formula, pixel by pixel.
RowTally tally_directly(const std::vector<std::int16_t>& row, int u_first, int u_end,
                        const RowHeightParams& p, std::vector<std::uint32_t>& counts) {
  RowTally t;
  for (int u = u_first; u < u_end; ++u) {
    const int d16 = row[static_cast<std::size_t>(u)];
    if (d16 < p.min_d16) {
      continue;
    }
    ++t.valid;
    const float height =
        (p.coefficient16 + p.slope16 * static_cast<float>(u)) / static_cast<float>(d16) +
        p.offset_m;
    int bin = static_cast<int>(height * p.inverse_bin);
    bin = bin < 0 ? 0 : (bin > p.last_bin ? p.last_bin : bin);
    ++counts[static_cast<std::size_t>(bin)];
    if (height > p.t_g_m) {
      ++t.below;
      t.column_sum += u;
    }
  }
  return t;
}

// The vectorised tally puts every pixel in the bin the formula gives and counts the same
// pixels below the floor, over rows with invalid pixels, heights above the camera (bin 0)
// and below the last bin, and lengths that leave a scalar tail.
TEST(HeightTally, EqualsTheFormulaPixelByPixel) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> disparity(-16, 40 * 16);
  RowHeightParams p;
  p.slope16 = 0.0004F * 16.0F;
  p.offset_m = 0.01F;
  p.inverse_bin = 100.0F;
  p.t_g_m = 0.82F;
  p.min_d16 = 16;
  p.last_bin = 150;
  for (const int width : {7, 64, 301}) {
    for (const float coefficient : {-50.0F, 0.0F, 150.0F, 400.0F}) {
      p.coefficient16 = coefficient;
      std::vector<std::int16_t> row(static_cast<std::size_t>(width));
      for (auto& d : row) {
        d = static_cast<std::int16_t>(disparity(rng));
      }
      const int u_first = width > 10 ? 3 : 0;
      std::vector<std::uint32_t> expected(static_cast<std::size_t>(p.last_bin + 1), 0);
      const RowTally want = tally_directly(row, u_first, width, p, expected);
      std::vector<std::uint32_t> counts(static_cast<std::size_t>(p.last_bin + 2), 0);
      const RowTally got = tally_row_heights(row.data(), u_first, width, p, counts.data());
      EXPECT_EQ(got.valid, want.valid) << width;
      EXPECT_EQ(got.below, want.below) << width;
      EXPECT_EQ(got.column_sum, want.column_sum) << width;
      counts.pop_back();  // the entry for pixels without depth
      EXPECT_EQ(counts, expected) << width << " " << coefficient;
      const RowTally unbinned = tally_row_heights(row.data(), u_first, width, p, nullptr);
      EXPECT_EQ(unbinned.valid, want.valid);
      EXPECT_EQ(unbinned.below, want.below);
      EXPECT_EQ(unbinned.column_sum, want.column_sum);
      if (width == 301 && coefficient > 300.0F) {
        EXPECT_GT(want.below, 0U);  // both sides of T_G are exercised
        EXPECT_LT(want.below, want.valid);
      }
    }
  }
}

}  // namespace
}  // namespace stepguard::height_tally_test
