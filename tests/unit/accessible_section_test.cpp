#include "pipeline/hazards/accessible_section.h"

#include <gtest/gtest.h>

#include <numbers>

#include "pipeline/geometry/ground_geometry.h"
#include "synthetic_disparity.h"

namespace stepguard::accessible_section_test {
namespace {

// A rollator mount looking 20 degrees down over a 320x240 disparity with depth in every
// column: the floor from 1.18 m on.
class AccessibleSectionTest : public ::testing::Test {
 protected:
  RectifiedGeometry geometry_ = testing::seed_geometry();
  Mount mount_{0.78, 20.0, 0.0};
  AccessibleSectionParams params_;
  cv::Rect all_{0, 0, 320, 240};

  FreePath compute(AccessibleSection& section, const std::vector<testing::FloorBox>& boxes) {
    return section.compute(testing::floor_with_boxes_disparity(geometry_, mount_, boxes), all_, 1,
                           mount_);
  }
  // Share of the image rows below `v_from` that is accessible, in columns [u0, u1).
  static double share(const cv::Mat& mask, int u0, int u1, int v0, int v1) {
    return cv::countNonZero(mask(cv::Rect(u0, v0, u1 - u0, v1 - v0))) /
           static_cast<double>((u1 - u0) * (v1 - v0));
  }
};

TEST_F(AccessibleSectionTest, AFlatFloorIsAccessibleUpToTheHorizon) {
  AccessibleSection section(params_, geometry_);
  const FreePath path = compute(section, {});
  cv::Mat mask;
  section.mask(1.0, mask);
  // The horizon is at row 120 - 500 tan(20 deg) = -62: every row sees floor.
  EXPECT_GT(share(mask, 0, 320, 0, 240), 0.95);
  ASSERT_TRUE(path.seen);
  EXPECT_NEAR(path.bearing_deg, 0.0, 3.0);
  EXPECT_GT(path.reach_m, 5.0);
  // At 1.5 m (the default 1 m is below the view) the image spans 320 / f of the depth
  // there across: Z = 1.5 cos(20) + 0.78 sin(20) = 1.68 m, 1.07 m wide.
  params_.width_at_m = 1.5;
  AccessibleSection at_1_5(params_, geometry_);
  const FreePath wide = compute(at_1_5, {});
  const double theta = 20.0 * std::numbers::pi / 180.0;
  EXPECT_NEAR(wide.width_m, 320.0 / 500.0 * (1.5 * std::cos(theta) + 0.78 * std::sin(theta)), 0.03);
}

TEST_F(AccessibleSectionTest, ABoxBlocksTheFloorBehindItAndThePathGoesAround) {
  AccessibleSection section(params_, geometry_);
  // A box 60 cm wide across the middle at 2 m, standing 1 m tall.
  const FreePath path = compute(section, {{2.0, 2.4, -0.3, 0.3, 1.0}});
  cv::Mat mask;
  section.mask(1.0, mask);
  // The box's columns above its foot are not accessible; its front at 2 m is row ~125.
  EXPECT_LT(share(mask, 140, 180, 0, 110), 0.05);
  EXPECT_GT(share(mask, 140, 180, 160, 240), 0.9) << "the floor before it is";
  ASSERT_TRUE(path.seen);
  EXPECT_GT(std::abs(path.bearing_deg), 8.0) << "the free path passes beside the box";
}

TEST_F(AccessibleSectionTest, AStepDownIsNotDirectlyAccessible) {
  AccessibleSection section(params_, geometry_);
  const cv::Mat d = testing::floor_disparity(geometry_, mount_, 2.0, 0.12);
  section.compute(d, all_, 1, mount_);
  cv::Mat mask;
  section.mask(1.0, mask);
  const int edge_row = static_cast<int>(row_for_floor_distance(2.0, geometry_, mount_));  // 131
  EXPECT_GT(share(mask, 0, 320, edge_row + 16, 240), 0.95);
  EXPECT_LT(share(mask, 0, 320, 0, edge_row - 16), 0.05) << "the lower floor is beyond the curb";
}

TEST_F(AccessibleSectionTest, NoDepthIsNotAccessible) {
  AccessibleSection section(params_, geometry_);
  cv::Mat d = testing::floor_disparity(geometry_, mount_, -1.0, 0.0);
  d(cv::Rect(0, 160, 320, 80)).setTo(-16);  // the bottom third unmatched
  const FreePath path = section.compute(d, all_, 1, mount_);
  EXPECT_FALSE(path.seen) << "the section starts at the image bottom";
  EXPECT_EQ(path.accessible_share, 0.0);
}

TEST_F(AccessibleSectionTest, ScoresOrderTheBlocksForAThresholdSweep) {
  AccessibleSection section(params_, geometry_);
  compute(section, {{2.0, 2.4, -0.3, 0.3, 1.0}});
  cv::Mat tight, loose;
  section.mask(1.0, tight);
  section.mask(1e9, loose);
  EXPECT_GE(cv::countNonZero(loose), cv::countNonZero(tight));
  cv::Mat inside;
  cv::bitwise_and(tight, loose, inside);
  EXPECT_EQ(cv::countNonZero(inside), cv::countNonZero(tight)) << "nested as the threshold grows";
}

}  // namespace
}  // namespace stepguard::accessible_section_test
