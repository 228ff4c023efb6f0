// Walking up to a box through the real stages and the service: the obstacle is found at
// its distance in the centre sector, and told by the sound map's double beeps once it is
// within the safety distance, not before it is in view.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "alerts/tone.h"
#include "daemon/logger.h"
#include "daemon/service.h"
#include "tools/scenegen/labels.h"
#include "walk_fixture.h"

namespace stepguard::testing {
namespace {

namespace fs = std::filesystem;

// At the seed mount (0.78 m, 38 degrees: the floor from 0.62 m to 1.69 m, and 10 cm above
// it from 1.4 m; ObstacleScene covers a mount that looks further) towards a box
// 40 cm wide and 50 cm tall at 3.6 m, stopping 1.0 m before it for 1.5 s.
scenegen::Scene box_walk() {
  scenegen::Scene scene;
  scene.name = "box-walk";
  scene.description = "walk up to a 40 x 40 x 50 cm box at 3.6 m and stop 1 m before it";
  scene.boxes = {{-0.2, 0.2, 3.6, 4.0, 0.5}};
  scene.walk.start_z_m = 0.0;
  scene.walk.speed_mps = 1.0;
  scene.walk.stop_at_z_m = 2.6;
  scene.walk.stand_s = 1.5;
  scene.walk.duration_s = 4.5;
  scene.render.noise_sigma = 1.0;
  scenegen::set_resolution(scene, 320, 240);
  return scene;
}

TEST(ObstacleWalk, TheBoxIsFoundAtItsDistanceInTheCentreSector) {
  const scenegen::Scene scene = box_walk();
  const fs::path walk = generated_scene(scene, "box-walk-v1-320x240");
  const std::vector<HazardReport> reports = replay_walk(walk, Config{});
  const std::vector<scenegen::FrameTruth> truth = scenegen::walk_truth(scene);
  ASSERT_EQ(reports.size(), truth.size());
  int in_view = 0, found = 0, false_sides = 0;
  double worst = 0.0, sum = 0.0;
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const double range_m = scene.boxes[0].z0 - truth[i].foot_z_m;
    const ObstacleReport& o = reports[i].obstacles;
    if (range_m > 1.8) {
      // Not yet in view (the top rows meet the floor at 1.69 m): nothing to report.
      EXPECT_EQ(o.clusters, 0) << "frame " << i << ", box at " << range_m << " m";
      continue;
    }
    if (range_m > 1.3) {
      // Coming into view at the top of the image: the top rows' rays pass 10 cm above the
      // floor (obstacles.min_height_m) only from 1.4 m, and the matcher's window needs rows.
      continue;
    }
    ++in_view;
    if (o.nearest == 1) {
      ++found;
      const double error = std::abs(o.sector[1].distance_m - range_m) / range_m;
      worst = std::max(worst, error);
      sum += error;
    }
    false_sides += o.sector[0].distance_m >= 0.0 || o.sector[2].distance_m >= 0.0;
  }
  std::printf(
      "box in view in %d frames, found ahead in %d; distance error mean %.1f %%, "
      "worst %.1f %%; %d frames with a side sector too\n",
      in_view, found, 100.0 * sum / std::max(found, 1), 100.0 * worst, false_sides);
  ASSERT_GT(in_view, 30);
  EXPECT_GE(found, in_view * 95 / 100);
  EXPECT_LT(worst, 0.05);
}

TEST(ObstacleWalk, TheServiceDoubleBeepsOnceTheBoxIsNear) {
  const scenegen::Scene scene = box_walk();
  const fs::path walk = generated_scene(scene, "box-walk-v1-320x240");
  Config config;
  config.source.path = walk.string();
  const ServicePlay play = played_by_service(config, "stepguard-obstacle-walk");
  const std::vector<std::int16_t>& stereo = play.stereo;
  const int rate = config.audio.sample_rate_hz;
  // Beeps: runs of sound split at 10 ms of silence (the double beep's gap is 40 ms).
  std::vector<std::pair<std::size_t, std::size_t>> beeps;
  for (std::size_t i = 0; i < stereo.size() / 2; ++i) {
    if (std::abs(stereo[2 * i]) > 200 || std::abs(stereo[2 * i + 1]) > 200) {
      if (!beeps.empty() && i - beeps.back().second < static_cast<std::size_t>(rate / 100)) {
        beeps.back().second = i + 1;
      } else {
        beeps.emplace_back(i, i + 1);
      }
    }
  }
  const auto at_s = [&](std::size_t frame) { return static_cast<double>(frame) / rate; };
  // The box's part more than 10 cm above the floor comes into view at about 1.4 m (2.2 s
  // into the walk): at this steep mount the safety distance of 2 m is out of sight. The
  // decision is checked on the frames' timestamps (the same at any machine speed); where
  // the beeps fall in the stream moves with the load and is printed.
  const double in_view_s = (scene.boxes[0].z0 - 1.4) / scene.walk.speed_mps;
  ASSERT_FALSE(play.cues.empty());
  std::printf(
      "box in view at %.2f s; cue %s at %.2f s of the walk; first beep at %.2f s of "
      "the stream, %zu beeps\n",
      in_view_s, play.cues[0].cue.c_str(), play.cues[0].t_s,
      beeps.empty() ? -1.0 : at_s(beeps[0].first), beeps.size());
  EXPECT_EQ(play.cues[0].cue, "obstacle");
  EXPECT_GT(play.cues[0].t_s, in_view_s - 0.1) << "a cue before the box was in view";
  EXPECT_LT(play.cues[0].t_s, in_view_s + 1.0);
  ASSERT_GE(beeps.size(), 4u);
  const double short_s = config.audio.beep_s / 2.0;
  for (std::size_t k = 0; k + 1 < 4; k += 2) {
    EXPECT_NEAR(at_s(beeps[k].second - beeps[k].first), short_s, 0.01) << k;
    EXPECT_NEAR(at_s(beeps[k + 1].first - beeps[k].first), 2.0 * short_s, 0.01) << k;
    // Dead ahead: both ears alike.
    double left = 0.0, right = 0.0;
    for (std::size_t i = beeps[k].first; i < beeps[k].second; ++i) {
      left += std::abs(stereo[2 * i]);
      right += std::abs(stereo[2 * i + 1]);
    }
    EXPECT_NEAR(left / right, 1.0, 0.05);
  }
}

}  // namespace
}  // namespace stepguard::testing
