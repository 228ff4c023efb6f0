#include "pipeline/hazards/obstacle_detector.h"

#include <random>

#include <gtest/gtest.h>

#include "synthetic_disparity.h"

namespace stepguard::obstacle_detector_test {
namespace {

// A rollator mount looking further ahead than the seed's (15 degrees down: the floor out
// to beyond 5 m at 320x240), where obstacles 1-3 m away are in view.
class ObstacleDetectorTest : public ::testing::Test {
 protected:
  RectifiedGeometry geometry_ = testing::seed_geometry();
  Mount mount_{0.78, 15.0, 0.0};
  ObstacleParams params_ = wide();
  cv::Rect all_{0, 0, 320, 240};

  // The synthetic disparity has depth in every column: sectors over 60 degrees.
  static ObstacleParams wide() {
    ObstacleParams p;
    p.field_deg = 60.0;
    return p;
  }

  ObstacleReport detect(const std::vector<testing::FloorBox>& boxes) {
    ObstacleDetector detector(params_, geometry_);
    return detector.detect(testing::floor_with_boxes_disparity(geometry_, mount_, boxes), all_, 1,
                           mount_);
  }
};

TEST_F(ObstacleDetectorTest, FlatFloorHasNoObstacle) {
  const ObstacleReport report = detect({});
  EXPECT_EQ(report.sectors, 3);
  EXPECT_EQ(report.clusters, 0);
  EXPECT_EQ(report.nearest, -1);
  for (int s = 0; s < 3; ++s) {
    EXPECT_LT(report.sector[static_cast<std::size_t>(s)].distance_m, 0.0);
  }
}

TEST_F(ObstacleDetectorTest, SectorsSplitTheFieldLeftToRight) {
  const ObstacleReport report = detect({});
  EXPECT_DOUBLE_EQ(report.sector[0].bearing_min_deg, -30.0);
  EXPECT_DOUBLE_EQ(report.sector[1].bearing_min_deg, -10.0);
  EXPECT_DOUBLE_EQ(report.sector[2].bearing_max_deg, 30.0);
}

TEST_F(ObstacleDetectorTest, BoxAheadIsInTheCentreAtItsDistance) {
  for (const double at_m : {1.0, 1.5, 2.0, 2.5, 3.0}) {
    SCOPED_TRACE(at_m);
    const ObstacleReport report = detect({{at_m, at_m + 0.3, -0.15, 0.15, 0.4}});
    ASSERT_EQ(report.nearest, 1);
    EXPECT_NEAR(report.sector[1].distance_m, at_m, 0.05 * at_m);
    EXPECT_NEAR(report.sector[1].bearing_deg, 0.0, 3.0);
    EXPECT_NEAR(report.sector[1].height_m, 0.4, 0.05);
    EXPECT_LT(report.sector[0].distance_m, 0.0);
    EXPECT_LT(report.sector[2].distance_m, 0.0);
    EXPECT_EQ(report.clusters, 1);
  }
}

TEST_F(ObstacleDetectorTest, PoleToTheSideIsInItsSector) {
  // A 6 cm pole 1 m tall, 2.5 m ahead and 0.7 m to the left (bearing about -15.6 degrees).
  const ObstacleReport left = detect({{2.5, 2.56, -0.73, -0.67, 1.0}});
  ASSERT_EQ(left.nearest, 0);
  EXPECT_NEAR(left.sector[0].distance_m, std::hypot(2.5, 0.7), 0.05 * 2.6);
  EXPECT_NEAR(left.sector[0].bearing_deg, -15.6, 2.0);
  EXPECT_LT(left.sector[1].distance_m, 0.0);
  const ObstacleReport right = detect({{2.5, 2.56, 0.67, 0.73, 1.0}});
  EXPECT_EQ(right.nearest, 2);
}

TEST_F(ObstacleDetectorTest, EachSectorTellsItsOwnNearest) {
  const ObstacleReport report =
      detect({{1.2, 1.5, -0.6, -0.3, 0.5}, {2.8, 3.1, -0.2, 0.2, 0.6}, {2.0, 2.2, 0.5, 0.8, 0.3}});
  EXPECT_EQ(report.clusters, 3);
  EXPECT_EQ(report.nearest, 0);
  EXPECT_NEAR(report.sector[1].distance_m, 2.8, 0.14);
  EXPECT_GT(report.sector[0].distance_m, 0.0);
  EXPECT_GT(report.sector[2].distance_m, 0.0);
}

TEST_F(ObstacleDetectorTest, WhatStandsLowerThanTheThresholdIsNotAnObstacle) {
  EXPECT_EQ(detect({{1.5, 1.8, -0.2, 0.2, 0.06}}).clusters, 0);
  params_.min_height_m = 0.04;
  EXPECT_EQ(detect({{1.5, 1.8, -0.2, 0.2, 0.06}}).clusters, 1);
}

TEST_F(ObstacleDetectorTest, BeyondTheRangeIsNotReported) {
  params_.max_range_m = 2.0;
  EXPECT_EQ(detect({{2.5, 2.8, -0.2, 0.2, 0.5}}).clusters, 0);
  EXPECT_EQ(detect({{1.5, 1.8, -0.2, 0.2, 0.5}}).clusters, 1);
}

TEST_F(ObstacleDetectorTest, StrayMatchesAreNotAnObstacle) {
  // A floor with scattered wrong disparities, as a matcher leaves on low texture: single
  // pixels read as standing high, but no surface.
  cv::Mat d = testing::floor_with_boxes_disparity(geometry_, mount_, {});
  std::mt19937 random(7);
  std::uniform_int_distribution<int> u(0, 319), v(0, 239), bump(16 * 3, 16 * 12);
  for (int i = 0; i < 150; ++i) {
    auto& px = d.at<short>(v(random), u(random));
    if (px > 0)
      px = static_cast<short>(px + bump(random));
  }
  ObstacleDetector detector(params_, geometry_);
  EXPECT_EQ(detector.detect(d, all_, 1, mount_).clusters, 0);
}

TEST_F(ObstacleDetectorTest, HeightsAreTakenAboveTheFloorTheMountSees) {
  // The rig rolled by 6 degrees and tilted a little further: a floor that the configured
  // mount would see rising to one side is still flat for the tracked one.
  const Mount rolled{0.80, 18.0, 6.0};
  const cv::Mat d =
      testing::floor_with_boxes_disparity(geometry_, rolled, {{2.0, 2.3, -0.15, 0.15, 0.4}});
  ObstacleDetector detector(params_, geometry_);
  const ObstacleReport report = detector.detect(d, all_, 1, rolled);
  EXPECT_EQ(report.clusters, 1);
  EXPECT_NEAR(report.sector[1].distance_m, 2.0, 0.1);
  // Against the configured mount the rolled floor stands up at the side, and shows as an
  // obstacle: what the tracked floor is for.
  EXPECT_GT(detector.detect(d, all_, 1, mount_).clusters, 0);
}

TEST_F(ObstacleDetectorTest, OutsideTheRoiIsNotRead) {
  const cv::Mat d =
      testing::floor_with_boxes_disparity(geometry_, mount_, {{2.0, 2.3, -0.15, 0.15, 0.4}});
  ObstacleDetector detector(params_, geometry_);
  EXPECT_EQ(detector.detect(d, cv::Rect(0, 0, 100, 240), 1, mount_).clusters, 0);
}

TEST_F(ObstacleDetectorTest, SectorCountComesFromTheParameters) {
  params_.sectors = 5;
  params_.field_deg = 50.0;
  const ObstacleReport report = detect({{2.0, 2.3, -0.15, 0.15, 0.4}});
  EXPECT_EQ(report.sectors, 5);
  EXPECT_EQ(report.nearest, 2);
  EXPECT_DOUBLE_EQ(report.sector[4].bearing_max_deg, 25.0);
}

}  // namespace
}  // namespace stepguard::obstacle_detector_test
