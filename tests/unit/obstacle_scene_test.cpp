#include <gtest/gtest.h>

#include <cstdio>

#include "rendered_stages.h"

namespace stepguard::obstacle_scene_test {
namespace {

// Obstacles rendered by the scene generator and seen through the real stages (matcher,
// ground tracking, obstacle detection) at the service's 320x240, from a rollator mount
// looking 20 degrees down so that the floor out to 5 m is in view (the seed's 38 degrees
// ends at 1.7 m), its drop-off bands moved to the floor it sees.
class ObstacleScene : public ::testing::Test {
 protected:
  ObstacleScene() {
    scene_.rig.tilt_deg = 20.0;
    scenegen::set_resolution(scene_, 320, 240);
    config_.rectifier = {320, 240};
    config_.mount.camera_height_m = scene_.rig.camera_height_m;
    config_.mount.tilt_deg = scene_.rig.tilt_deg;
    // The drop-off bands where this mount sees the floor (from 1.18 m).
    config_.dropoff.danger_distance_m = 1.6;
    config_.dropoff.warning_distance_m = 2.4;
    config_.ground_fit.region_distance_m = 2.4;
  }

  // The report of the last of `frames` frames seen from z = 0 (the tracker settles on the
  // floor over the first ones), each with its own pixel noise.
  HazardReport look(const std::vector<scenegen::Box>& boxes, int frames = 4) {
    scene_.boxes = boxes;
    testing::RenderedStages rendered(scene_, config_);
    HazardReport report;
    for (int i = 0; i < frames; ++i) {
      report = rendered.look(rendered.renderer().pose_at(0.0, 0.0));
    }
    return report;
  }

  scenegen::Scene scene_;
  Config config_;
};

TEST_F(ObstacleScene, BoxAheadIsFoundWithinFivePercentFromOneToThreeMetres) {
  scene_.render.noise_sigma = 1.0;
  double worst = 0.0;
  for (const double at_m : {1.0, 1.5, 2.0, 2.5, 3.0}) {
    SCOPED_TRACE(at_m);
    // 16 cm wide: within the centre sector (+-6 degrees) from 1 m on.
    const HazardReport report = look({{-0.08, 0.08, at_m, at_m + 0.3, 0.5}});
    const ObstacleReport& o = report.obstacles;
    ASSERT_EQ(o.sectors, 3);
    ASSERT_EQ(o.nearest, 1) << "centre sector";
    const double error = std::abs(o.sector[1].distance_m - at_m) / at_m;
    std::printf("box at %.1f m: seen at %.3f m (%.1f %%), %.2f m tall, %d cluster(s)\n", at_m,
                o.sector[1].distance_m, 100.0 * error, o.sector[1].height_m, o.clusters);
    EXPECT_LT(error, 0.05);
    worst = std::max(worst, error);
    EXPECT_LT(o.sector[0].distance_m, 0.0);
    EXPECT_LT(o.sector[2].distance_m, 0.0);
  }
  std::printf("worst distance error %.1f %%\n", 100.0 * worst);
}

TEST_F(ObstacleScene, PolesToEachSideAreInTheirSectors) {
  // 8 cm poles 1 m tall, 2 m ahead: 0.55 m to the right (15 degrees, near the edge of the
  // camera's +-17), and 0.28 m to the left (8 degrees: left of about -9 degrees the image
  // has no depth, since its first d_max columns have no match in the right image).
  const HazardReport left = look({{-0.32, -0.24, 2.0, 2.08, 1.0}});
  ASSERT_EQ(left.obstacles.nearest, 0);
  EXPECT_NEAR(left.obstacles.sector[0].distance_m, std::hypot(2.0, 0.28), 0.05 * 2.02);
  EXPECT_NEAR(left.obstacles.sector[0].bearing_deg, -8.0, 1.5);
  EXPECT_LT(left.obstacles.sector[1].distance_m, 0.0);
  const HazardReport right = look({{0.51, 0.59, 2.0, 2.08, 1.0}});
  EXPECT_NEAR(right.obstacles.sector[2].distance_m, std::hypot(2.0, 0.55), 0.05 * 2.07);
  EXPECT_NEAR(right.obstacles.sector[2].bearing_deg, 15.4, 1.5);
  ASSERT_EQ(right.obstacles.nearest, 2);
  EXPECT_LT(right.obstacles.sector[1].distance_m, 0.0);
}

TEST_F(ObstacleScene, FlatTexturedFloorHasNoObstacleInAnyFrameOfAWalk) {
  scene_.render.noise_sigma = 2.0;
  scene_.boxes.clear();
  testing::RenderedStages rendered(scene_, config_);
  int frames_with_obstacles = 0;
  for (int i = 0; i < 30; ++i) {
    frames_with_obstacles +=
        rendered.look(rendered.renderer().pose_at(0.0, 0.1 * i)).obstacles.clusters > 0;
  }
  EXPECT_EQ(frames_with_obstacles, 0);
}

TEST_F(ObstacleScene, ALowBoxUnderTheThresholdIsNotAnObstacle) {
  EXPECT_EQ(look({{-0.2, 0.2, 1.5, 1.8, 0.06}}).obstacles.clusters, 0);
  EXPECT_GT(look({{-0.2, 0.2, 1.5, 1.8, 0.25}}).obstacles.clusters, 0);
}

}  // namespace
}  // namespace stepguard::obstacle_scene_test
