#include "pipeline/stereo/search_bands.h"

#include <gtest/gtest.h>

#include "pipeline/geometry/ground_geometry.h"
#include "pipeline/stereo/disparity_range.h"

namespace stepguard::search_bands_test {
namespace {

RectifiedGeometry geometry_320() {
  return RectifiedGeometry{cv::Size(320, 240), 500.0, 500.0, 159.5, 119.5, 0.12};
}

DisparityRange range_12_75() {
  DisparityRange range;
  range.min_disparity_px = 12;
  range.num_disparities = 64;
  range.block_size_px = 9;
  return range;
}

// Each row's band holds the floor's own disparity, with the drop and the rise on its
// edges, and is narrower than the whole range.
TEST(SearchBands, HoldTheFloorAndTheHazardsAroundIt) {
  const RectifiedGeometry geometry = geometry_320();
  const DisparityRange range = range_12_75();
  Mount mount;  // 0.78 m, 38 deg
  const DisparityPlane floor = floor_disparity_plane(mount, geometry);
  const FloorBandParams params{mount.camera_height_m, 0.5, 0.15};
  SearchBands bands;
  bands.set_full(range, 240);
  floor_search_bands(floor, params, range, 80, 315, bands);
  for (int v = 0; v < 240; v += 10) {
    const auto i = static_cast<std::size_t>(v);
    for (const int u : {80, 200, 315}) {
      const double d_floor = floor.at(u, v);
      const double d_drop = d_floor * 0.78 / (0.78 + 0.5);
      const double d_rise = d_floor * 0.78 / (0.78 - 0.15);
      EXPECT_LE(bands.lo[i], std::max<double>(range.min_disparity_px, d_drop)) << v;
      EXPECT_GE(bands.hi[i], std::min<double>(range.max_disparity_px(), d_rise)) << v;
      EXPECT_LE(bands.lo[i], d_floor);
      EXPECT_GE(bands.hi[i], std::min<double>(range.max_disparity_px(), d_floor));
    }
    // Not much wider than asked: rounding and a pixel each side, and the columns' spread.
    const double spread = std::abs(floor.at(315, v) - floor.at(80, v));
    const double d_floor = floor.at(200, v);
    const double wanted = d_floor * (0.78 / 0.63 - 0.78 / 1.28) + 2.0 * spread + 4.0;
    EXPECT_LE(bands.hi[i] - bands.lo[i], wanted) << v;
  }
  const double share = searched_share(bands, range);
  EXPECT_GT(share, 0.2);
  EXPECT_LT(share, 0.7);
}

// A camera looking at the horizon: rows above it have no floor, and search everything.
TEST(SearchBands, RowsWithoutFloorSearchTheWholeRange) {
  const RectifiedGeometry geometry = geometry_320();
  const DisparityRange range = range_12_75();
  Mount level;
  level.tilt_deg = 0.0;
  const DisparityPlane floor = floor_disparity_plane(level, geometry);
  SearchBands bands;
  bands.set_full(range, 240);
  floor_search_bands(floor, FloorBandParams{0.78, 0.5, 0.15}, range, 80, 315, bands);
  EXPECT_EQ(bands.lo[10], range.min_disparity_px);  // above the horizon
  EXPECT_EQ(bands.hi[10], range.max_disparity_px());
  EXPECT_LT(bands.hi[230], range.max_disparity_px());  // the floor near the feet
}

// A rise as tall as the camera is unbounded: the band runs to the largest disparity.
TEST(SearchBands, ARiseToTheCameraSearchesUpToTheNearestDepth) {
  const RectifiedGeometry geometry = geometry_320();
  const DisparityRange range = range_12_75();
  const DisparityPlane floor = floor_disparity_plane(Mount{}, geometry);
  SearchBands bands;
  bands.set_full(range, 240);
  floor_search_bands(floor, FloorBandParams{0.78, 0.5, 0.78}, range, 80, 315, bands);
  for (std::size_t v = 0; v < 240; ++v) {
    EXPECT_EQ(bands.hi[v], range.max_disparity_px());
  }
}

}  // namespace
}  // namespace stepguard::search_bands_test
