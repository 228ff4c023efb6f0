// Staircases rendered by the scene generator and modelled through the real stages (matcher,
// ground tracking, staircase detection) at 320x240, from a rollator mount looking 20
// degrees down: the model against the generator's true geometry.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "rendered_stages.h"

namespace stepguard::staircase_scene_test {
namespace {

struct Seen {
  StaircaseModel model;  // of the last frame
  int frames_with_stairs = 0;
  int frames_possible = 0;  // ... of which only the image cue saw them
  int frames = 0;
  double valid_depth_share = 0.0;  // of the last frame
};

// A scene seen from a rollator mount at 320x240, with a little pixel noise.
scenegen::Scene scene_of(const std::vector<scenegen::Edge>& edges,
                         const std::vector<scenegen::Box>& boxes, double tilt_deg,
                         double texture_contrast = 1.0) {
  scenegen::Scene scene;
  scene.rig.tilt_deg = tilt_deg;
  scene.edges = edges;
  scene.boxes = boxes;
  scene.render.noise_sigma = 1.0;
  scene.render.texture_contrast = texture_contrast;
  scenegen::set_resolution(scene, 320, 240);
  return scene;
}

// The stages' config for that mount, modelling every frame.
Config config_for(const scenegen::Scene& scene) {
  Config config;
  config.rectifier = {320, 240};
  config.mount.camera_height_m = scene.rig.camera_height_m;
  config.mount.tilt_deg = scene.rig.tilt_deg;
  if (scene.rig.tilt_deg < 30.0) {
    // The drop-off bands and the ground fit where this mount sees the floor.
    config.dropoff.danger_distance_m = 1.6;
    config.dropoff.warning_distance_m = 2.4;
    config.ground_fit.region_distance_m = 2.0;
  } else {
    config.ground_fit.region_distance_m = 0.75;  // the floor before the stairs
  }
  config.staircase.every_n_frames = 1;
  return config;
}

// Frames from z = 0 (standing, the tracker settles), each with its own pixel noise.
Seen look(const std::vector<scenegen::Edge>& edges, const std::vector<scenegen::Box>& boxes,
          double tilt_deg = 20.0, double texture_contrast = 1.0, int frames = 6) {
  const scenegen::Scene scene = scene_of(edges, boxes, tilt_deg, texture_contrast);
  const Config config = config_for(scene);
  testing::RenderedStages rendered(scene, config);
  HazardReport report;
  Seen seen;
  for (int i = 0; i < frames; ++i) {
    report = rendered.look(rendered.renderer().pose_at(0.0, 0.0));
    if (i >= 2) {
      ++seen.frames;
      seen.frames_with_stairs += report.staircase.direction != StairDirection::kNone;
      seen.frames_possible += report.staircase.direction == StairDirection::kPossible;
    }
  }
  seen.model = report.staircase;
  seen.valid_depth_share = report.valid_depth_share;
  const StaircaseModel& m = seen.model;
  std::printf(
      "  %s, %d steps, riser %.3f m, tread %.3f m, width %.2f m, at %.2f m, bearing %.1f, "
      "yaw %.1f deg; %d of %d frames\n",
      std::string(to_string(m.direction)).c_str(), m.steps, m.riser_m, m.tread_m, m.width_m,
      m.distance_m, m.bearing_deg, m.yaw_deg, seen.frames_with_stairs, seen.frames);
  return seen;
}

TEST(StaircaseScene, AscendingStairsAheadAreModelledWithinOnePointFiveCentimetres) {
  // From 1.4-1.6 m the first three treads are in view (the fourth, 0.68 m up, is seen
  // edge on).
  for (const double at_m : {1.4, 1.5, 1.6}) {
    SCOPED_TRACE(at_m);
    const Seen s = look({scenegen::stairs_up(at_m, 0.17, 0.30, 5)}, {});
    ASSERT_EQ(s.model.direction, StairDirection::kUp);
    EXPECT_EQ(s.model.steps, 3);
    EXPECT_NEAR(s.model.riser_m, 0.17, 0.015);
    EXPECT_NEAR(s.model.tread_m, 0.30, 0.015);
    EXPECT_NEAR(s.model.distance_m, at_m, 0.05 * at_m);
    EXPECT_NEAR(s.model.yaw_deg, 0.0, 5.0);
    EXPECT_EQ(s.frames_with_stairs, s.frames);
  }
}

TEST(StaircaseScene, SideOnStairsKeepTheirGeometry) {
  for (const double yaw : {30.0, -50.0, 70.0}) {
    SCOPED_TRACE(yaw);
    const Seen s = look({scenegen::stairs_up(2.2, 0.17, 0.30, 5, yaw)}, {});
    ASSERT_EQ(s.model.direction, StairDirection::kUp);
    EXPECT_NEAR(s.model.riser_m, 0.17, 0.015);
    ASSERT_GE(s.model.steps, 2) << "a tread needs two steps";
    EXPECT_NEAR(s.model.tread_m, 0.30, 0.015);
  }
}

// From 0.78 m a descending flight hides its treads behind their nosings until the user is
// near its top: seen from the seed mount (38 degrees) at 0.8 m, each tread shows a strip
// ending at its nosing.
TEST(StaircaseScene, DescendingStairsAreModelledFromNearTheirTop) {
  const Seen s = look({scenegen::stairs(0.8, 0.17, 0.28, 6)}, {}, 38.0);
  ASSERT_EQ(s.model.direction, StairDirection::kDown);
  EXPECT_NEAR(s.model.riser_m, 0.17, 0.015);
  if (s.model.steps > 1) {
    EXPECT_NEAR(s.model.tread_m, 0.28, 0.015);
  }
  EXPECT_NEAR(s.model.distance_m, 0.8, 0.15);
}

// A person on the stairs (a box 1.7 m tall, 30 to 40 cm wide) splits the treads behind it
// into regions either side, which stay one level each (section 5: "every step can be found
// split in different regions"). The matcher spreads the person's depth past their
// silhouette onto the cells of the tread behind; the tread is measured band by band across
// the stairs and the bands' median taken, so the bands beside the person do not move it.
TEST(StaircaseScene, APersonOnTheStairsHidesPartOfThemButNotTheStaircase) {
  for (const scenegen::Box& person :
       {scenegen::Box{-0.15, 0.15, 1.85, 2.05, 1.7}, scenegen::Box{-0.45, -0.05, 1.55, 1.75, 1.7},
        scenegen::Box{0.1, 0.5, 1.85, 2.05, 1.7}}) {
    SCOPED_TRACE(person.x0);
    const Seen s = look({scenegen::stairs_up(1.5, 0.17, 0.30, 5)}, {person});
    ASSERT_EQ(s.model.direction, StairDirection::kUp);
    EXPECT_EQ(s.model.steps, 3);
    EXPECT_NEAR(s.model.riser_m, 0.17, 0.015);
    EXPECT_NEAR(s.model.tread_m, 0.30, 0.015);
    EXPECT_NEAR(s.model.distance_m, 1.5, 0.075);
    EXPECT_EQ(s.frames_with_stairs, s.frames);
  }
}

// From the top of the flight, looking 40 or 45 degrees down from 0.4 to 0.7 m before its
// edge, the treads below show: a flight down of two steps or more, every riser within
// 1.5 cm. From 0.7 m the floor before the edge is in view and tracked, and the guided
// matcher searches only down to matcher.band_drop_m below it: the treads below that come
// into full view only as the quarter-size pass lowers those rows' bands to them
// (matcher.band_follow_drops; without it only the first step was modelled, a curb). (When
// the floor's end is below the view, the first step's distance is where its strip is first
// seen: 0.59 m for an edge at 0.4 m.) Two viewpoints read their treads short, 26.2 cm from 0.4 m at
// 45 degrees and 24.1 cm from 0.6 m, and closer than 0.6 m at 40 degrees the first tread is below
// the view and no flight is found (docs/perception.md).
TEST(StaircaseScene, DescendingStairsShowSeveralStepsLookingDownFromTheirTop) {
  struct Viewpoint {
    double tilt_deg, at_m;
    bool tread_holds;
  };
  for (const Viewpoint v :
       {Viewpoint{45.0, 0.4, false}, Viewpoint{45.0, 0.5, true}, Viewpoint{45.0, 0.6, false},
        Viewpoint{45.0, 0.7, true}, Viewpoint{40.0, 0.6, true}, Viewpoint{40.0, 0.7, true}}) {
    SCOPED_TRACE(::testing::Message() << v.tilt_deg << " deg from " << v.at_m << " m");
    const Seen s = look({scenegen::stairs(v.at_m, 0.17, 0.28, 6)}, {}, v.tilt_deg);
    ASSERT_EQ(s.model.direction, StairDirection::kDown);
    EXPECT_GE(s.model.steps, 2);
    EXPECT_NEAR(s.model.riser_m, 0.17, 0.015);
    if (v.tread_holds) {
      EXPECT_NEAR(s.model.tread_m, 0.28, 0.015);
    }
    // At the edge, or where the first strip shows when the floor's end is below the view.
    EXPECT_GE(s.model.distance_m, v.at_m - 0.05);
    EXPECT_LE(s.model.distance_m, v.at_m + 0.25);
    EXPECT_GE(s.frames_with_stairs, s.frames - 1);  // the arbiter confirms 3 of 5
  }
}

// Low risers (10 cm: the International Building Code's least, common on old and outdoor
// flights) and narrow flights (0.6 m, a flight between walls or a side stair, here built of
// boxes 0.6 m wide) are staircases like any other, up and down.
TEST(StaircaseScene, LowRisersAndNarrowFlightsAreSteps) {
  const Seen low_up = look({scenegen::stairs_up(1.5, 0.10, 0.28, 6)}, {});
  ASSERT_EQ(low_up.model.direction, StairDirection::kUp);
  EXPECT_GE(low_up.model.steps, 3);
  EXPECT_NEAR(low_up.model.riser_m, 0.10, 0.015);
  EXPECT_NEAR(low_up.model.tread_m, 0.28, 0.015);
  EXPECT_NEAR(low_up.model.distance_m, 1.5, 0.075);
  EXPECT_EQ(low_up.frames_with_stairs, low_up.frames);
  const Seen low_down = look({scenegen::stairs(0.5, 0.10, 0.28, 6)}, {}, 45.0);
  ASSERT_EQ(low_down.model.direction, StairDirection::kDown);
  EXPECT_GE(low_down.model.steps, 2);
  EXPECT_NEAR(low_down.model.riser_m, 0.10, 0.015);
  EXPECT_EQ(low_down.frames_with_stairs, low_down.frames);
  for (const double riser : {0.10, 0.17}) {
    SCOPED_TRACE(riser);
    std::vector<scenegen::Box> flight;
    for (int i = 0; i < 5; ++i) {
      flight.push_back({-0.3, 0.3, 1.5 + 0.28 * i, 4.0, riser * (i + 1)});
    }
    const Seen narrow = look({}, flight);
    ASSERT_EQ(narrow.model.direction, StairDirection::kUp);
    EXPECT_GE(narrow.model.steps, 2);
    EXPECT_NEAR(narrow.model.riser_m, riser, 0.015);
    EXPECT_NEAR(narrow.model.tread_m, 0.28, 0.015);
    EXPECT_NEAR(narrow.model.width_m, 0.6, 0.1);
    EXPECT_EQ(narrow.frames_with_stairs, narrow.frames);
  }
  // ... while low boxes, 8 to 12 cm tall and 40 to 50 cm wide, are no steps.
  EXPECT_EQ(
      look({},
           {{-0.2, 0.2, 1.8, 2.2, 0.08}, {0.4, 0.8, 2.4, 2.8, 0.10}, {-0.9, -0.4, 1.6, 2.0, 0.12}})
          .frames_with_stairs,
      0);
}

// A flight's direction, frame by frame, while the rig sways (2 degrees of tilt at a step's
// 1.8 Hz, 1 of roll at the stride's 0.9 Hz, which the ground tracker follows).
struct Directions {
  int up = 0, down = 0, flights_up = 0, flights_down = 0, frames = 0;
};

Directions directions_swaying(const std::vector<scenegen::Edge>& edges, double tilt_deg,
                              int frames = 40) {
  const scenegen::Scene scene = scene_of(edges, {}, tilt_deg);
  testing::RenderedStages rendered(scene, config_for(scene));
  Directions seen;
  for (int i = 0; i < frames; ++i) {
    const double t = i / scene.rig.rate_hz;
    scenegen::CameraPose pose = rendered.renderer().pose_at(0.0, 0.0);
    pose.tilt_deg += 2.0 * std::sin(2.0 * std::numbers::pi * 1.8 * t);
    pose.roll_deg += 1.0 * std::sin(2.0 * std::numbers::pi * 0.9 * t);
    const StaircaseModel& m = rendered.look(pose).staircase;
    if (i < 2) {
      continue;  // the tracker's first fits
    }
    ++seen.frames;
    seen.up += m.direction == StairDirection::kUp;
    seen.down += m.direction == StairDirection::kDown;
    seen.flights_up += m.direction == StairDirection::kUp && m.steps >= 2;
    seen.flights_down += m.direction == StairDirection::kDown && m.steps >= 2;
  }
  std::printf("  %.0f deg: up %d (flights %d), down %d (flights %d) of %d frames\n", tilt_deg,
              seen.up, seen.flights_up, seen.down, seen.flights_down, seen.frames);
  return seen;
}

// A flight down is never "up" and a flight up never a flight "down", seen from the top of a
// descending flight looking 40 to 45 degrees down, and before an ascending one, while the
// rig sways. (A single step down on a frame whose floor the tracker holds a few degrees off
// is no flight: the arbiter tells a flight down from two steps, a single one is the
// drop-off classifier's curb.)
TEST(StaircaseScene, AFlightsDirectionIsNeverConfusedWhileTheRigSways) {
  struct Viewpoint {
    double tilt_deg, at_m;
  };
  for (const Viewpoint v : {Viewpoint{45.0, 0.5}, Viewpoint{45.0, 0.7}, Viewpoint{40.0, 0.7}}) {
    SCOPED_TRACE(::testing::Message() << "down, " << v.tilt_deg << " deg from " << v.at_m << " m");
    const Directions d = directions_swaying({scenegen::stairs(v.at_m, 0.17, 0.28, 6)}, v.tilt_deg);
    EXPECT_EQ(d.up, 0);
    EXPECT_GE(2 * d.flights_down, d.frames);
  }
  const Directions up = directions_swaying({scenegen::stairs_up(1.5, 0.17, 0.30, 5)}, 20.0);
  EXPECT_EQ(up.flights_down, 0);
  EXPECT_GE(2 * up.flights_up, up.frames);
}

TEST(StaircaseScene, NoStaircaseOnFloorsWallsAndBoxes) {
  EXPECT_EQ(look({}, {}).frames_with_stairs, 0) << "flat floor";
  EXPECT_EQ(look({}, {{-3.0, 3.0, 2.5, 2.7, 2.0}}).frames_with_stairs, 0) << "wall";
  EXPECT_EQ(look({}, {{-0.2, 0.2, 1.8, 2.2, 0.15}, {0.4, 0.8, 2.4, 2.8, 0.32}}).frames_with_stairs,
            0)
      << "boxes the height of a step and of two";
  EXPECT_EQ(look({}, {{-0.3, 0.3, 2.0, 2.4, 0.5}}).frames_with_stairs, 0) << "a table-high box";
}

// The cells' classes (section 4's plane classification), counted over the grid of the last
// of four frames.
std::array<int, 5> surface_counts(const std::vector<scenegen::Edge>& edges,
                                  const std::vector<scenegen::Box>& boxes) {
  const scenegen::Scene scene = scene_of(edges, boxes, 20.0);
  const Config config = config_for(scene);
  testing::RenderedStages rendered(scene, config);
  for (int i = 0; i < 4; ++i) {
    rendered.look(rendered.renderer().pose_at(0.0, 0.0));
  }
  std::array<int, 5> counts{};
  for (const SurfaceClass c : rendered.stages().staircase_detector()->surfaces()) {
    ++counts[static_cast<std::size_t>(c)];
  }
  std::printf("  cells: floor %d, step %d, wall %d, obstacle %d, none %d\n",
              counts[static_cast<std::size_t>(SurfaceClass::kFloor)],
              counts[static_cast<std::size_t>(SurfaceClass::kStep)],
              counts[static_cast<std::size_t>(SurfaceClass::kWall)],
              counts[static_cast<std::size_t>(SurfaceClass::kObstacle)],
              counts[static_cast<std::size_t>(SurfaceClass::kNone)]);
  return counts;
}

TEST(StaircaseScene, PlanesAreClassedAsFloorStepWallOrObstacle) {
  const auto at = [](const std::array<int, 5>& counts, SurfaceClass c) {
    return counts[static_cast<std::size_t>(c)];
  };
  // Stairs: the floor before them, their treads as steps, their risers as vertical planes.
  const auto stairs = surface_counts({scenegen::stairs_up(1.5, 0.17, 0.30, 5)}, {});
  EXPECT_GT(at(stairs, SurfaceClass::kFloor), 200);
  EXPECT_GT(at(stairs, SurfaceClass::kStep), 200);
  EXPECT_GT(at(stairs, SurfaceClass::kWall), 40);
  // A flat floor: floor, no wall, no step. (A fifth of its cells, far off where the depth's
  // noise tilts them or sets them off the tracked floor's height, come out as obstacles:
  // the class is not evidence on its own; the obstacle detector decides by height.)
  const auto floor = surface_counts({}, {});
  EXPECT_GT(at(floor, SurfaceClass::kFloor), 1000);
  EXPECT_EQ(at(floor, SurfaceClass::kStep), 0);
  EXPECT_LT(at(floor, SurfaceClass::kWall), 20);
  EXPECT_GT(at(floor, SurfaceClass::kFloor), 3 * at(floor, SurfaceClass::kObstacle));
  // A wall across the way: vertical planes, no step.
  const auto wall = surface_counts({}, {{-3.0, 3.0, 2.5, 2.7, 2.0}});
  EXPECT_GT(at(wall, SurfaceClass::kWall), 500);
  EXPECT_EQ(at(wall, SurfaceClass::kStep), 0);
  // A table-high box: its faces vertical, its top an obstacle (horizontal, but no step).
  const auto box = surface_counts({}, {{-0.3, 0.3, 1.6, 2.0, 0.5}});
  EXPECT_GT(at(box, SurfaceClass::kWall), 40);
  EXPECT_GT(at(box, SurfaceClass::kObstacle), 10);
  EXPECT_EQ(at(box, SurfaceClass::kStep), 0);
}

// Where the matcher cannot read the floor (no texture: painted concrete, glare), the left
// image still shows the stairs' edges, shade against shade: "possible stairs", so the user
// is not told "safe" on a staircase; the same untextured floor without stairs shows none.
TEST(StaircaseScene, StairEdgesInTheImageArePossibleStairsWhereDepthFails) {
  const Seen stairs = look({scenegen::stairs_up(1.5, 0.17, 0.30, 5)}, {}, 20.0, 0.0);
  std::printf("  untextured stairs: valid depth share %.2f, possible in %d of %d frames\n",
              stairs.valid_depth_share, stairs.frames_possible, stairs.frames);
  EXPECT_LT(stairs.valid_depth_share, 0.3) << "the matcher must be unable to read them";
  // Enough for the arbiter's 3 of 5.
  EXPECT_GE(4 * stairs.frames_possible, 3 * stairs.frames);
  const Seen floor = look({}, {}, 20.0, 0.0);
  EXPECT_EQ(floor.frames_with_stairs, 0);
  // Textured stairs are modelled from depth, not merely possible.
  EXPECT_EQ(look({scenegen::stairs_up(1.5, 0.17, 0.30, 5)}, {}).frames_possible, 0);
}

}  // namespace
}  // namespace stepguard::staircase_scene_test
