// The staircase model on the rendered walks that approach the top of a flight down (the
// scene generator's stairs-down presets and the demo walk: 8 risers of 17 cm, 28 cm
// treads), through the service's threaded pipeline, from the stereo pair and from the
// depth camera, carried still and with walking's motion (tilt +-5 degrees at 1.8 Hz, roll
// +-2, bumps): a flight down is never modelled, nor told, as one up.

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "alerts/arbiter.h"
#include "walk_fixture.h"

namespace stepguard::testing::staircase_walk_test {
namespace {

struct Directions {
  int frames = 0, modelled = 0;
  int up = 0, flights_up = 0, down = 0, flights_down = 0;
  int told_up = 0, told_down = 0;  // the arbiter's stairs cues
};

Directions directions(const std::vector<HazardReport>& reports) {
  Directions d;
  Arbiter arbiter(Config{}.arbiter);
  for (const HazardReport& r : reports) {
    ++d.frames;
    const StaircaseModel& m = r.staircase;
    d.modelled += m.t_ns != 0 && m.direction != StairDirection::kNone;
    d.up += m.direction == StairDirection::kUp;
    d.flights_up += m.direction == StairDirection::kUp && m.steps >= 2;
    d.down += m.direction == StairDirection::kDown;
    d.flights_down += m.direction == StairDirection::kDown && m.steps >= 2;
    if (const auto event = arbiter.update(r, r.t_mono_ns); event && event->cue == Cue::kStairs) {
      d.told_up += event->stairs == StairDirection::kUp;
      d.told_down += event->stairs == StairDirection::kDown;
    }
  }
  return d;
}

TEST(StaircaseWalks, AFlightDownIsNeverStairsUp) {
  std::printf("%-22s %-7s %6s %4s %10s %5s %12s %10s\n", "walk", "camera", "frames", "up",
              "flights up", "down", "flights down", "told down");
  for (const std::string preset : {"stairs-down", "stairs-down-walking", "noisy-stairs",
                                   "low-texture-stairs", "demo-walk", "demo-walk-walking"}) {
    const auto walk = generated_walk(preset, 640, 480);
    for (const bool depth_camera : {false, true}) {
      SCOPED_TRACE(preset + (depth_camera ? " (depth camera)" : " (stereo)"));
      const Directions d = directions(depth_camera ? replay_depth_walk(walk, preset, Config{})
                                                   : replay_walk(walk, Config{}));
      std::printf("%-22s %-7s %6d %4d %10d %5d %12d %10d\n", preset.c_str(),
                  depth_camera ? "depth" : "stereo", d.frames, d.up, d.flights_up, d.down,
                  d.flights_down, d.told_down);
      EXPECT_GT(d.frames, 100);
      EXPECT_EQ(d.up, 0);
      EXPECT_EQ(d.told_up, 0);
    }
  }
}

}  // namespace
}  // namespace stepguard::testing::staircase_walk_test
