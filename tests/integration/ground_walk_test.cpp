// Walks carried with a body-worn rig's motion (tilt +-5 deg at the step frequency, roll
// +-2 deg, 1.5 cm bob, bumps): the ground tracker must keep the classifier's floor where
// it is, where the fixed mount of the seed paper calls the swinging floor a drop-off
// (robotic-sensing-partially-sighted.txt, sections 2 and 3.2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "alerts/arbiter.h"
#include "tests/support/mount_truth.h"
#include "tools/scenegen/presets.h"
#include "walk_fixture.h"

namespace stepguard::testing {
namespace {

namespace fs = std::filesystem;

struct Rates {
  int danger = 0, danger_hit = 0, safe = 0, safe_false_danger = 0;
  double recall() const { return danger ? static_cast<double>(danger_hit) / danger : 1.0; }
  double false_danger() const { return safe ? static_cast<double>(safe_false_danger) / safe : 0.0; }
};

Rates rates(const fs::path& walk, const std::vector<HazardReport>& reports) {
  std::map<std::int64_t, DropOffState> labels;
  for (const Label& l : read_labels(walk)) {
    labels[l.t_ns] = l.state;
  }
  Rates r;
  for (const HazardReport& report : reports) {
    const DropOffState label = labels.at(report.t_ns);
    const bool danger = report.dropoff.state == DropOffState::kDanger;
    if (label == DropOffState::kDanger) {
      ++r.danger, r.danger_hit += danger;
    } else if (label == DropOffState::kSafe) {
      ++r.safe, r.safe_false_danger += danger;
    }
  }
  return r;
}

Config fixed_mount() {
  Config config;
  config.ground.enabled = false;
  return config;
}

TEST(GroundWalks, AFloorSwingingFiveDegreesStaysSafeWhenTracked) {
  const fs::path walk = generated_walk("flat-floor-walking", 640, 480);
  const Rates fixed = rates(walk, replay_walk(walk, fixed_mount()));
  const std::vector<HazardReport> tracked_reports = replay_walk(walk, Config{});
  const Rates tracked = rates(walk, tracked_reports);

  // How far the tracked pose is from the rig's true one, after the first second.
  const std::map<std::int64_t, Mount> truth = read_true_mounts(walk);
  double tilt_sq = 0.0, tilt_max = 0.0, roll_max = 0.0, height_max = 0.0;
  int n = 0, tracked_frames = 0;
  for (const HazardReport& r : tracked_reports) {
    tracked_frames += r.ground.state == GroundState::kTracked;
    if (r.frame_index < 20) {
      continue;
    }
    const Mount& m = truth.at(r.t_ns);
    const double tilt = r.ground.mount.tilt_deg - m.tilt_deg;
    tilt_sq += tilt * tilt, ++n;
    tilt_max = std::max(tilt_max, std::abs(tilt));
    roll_max = std::max(roll_max, std::abs(r.ground.mount.roll_deg - m.roll_deg));
    height_max = std::max(height_max, std::abs(r.ground.mount.camera_height_m - m.camera_height_m));
  }
  std::printf(
      "flat floor, tilt +-5 deg: false danger %.1f %% with the fixed mount, %.1f %% tracked; "
      "tracked %d/%zu frames; tilt error RMS %.2f deg, max %.2f deg; roll max %.2f deg; "
      "height max %.1f mm\n",
      100.0 * fixed.false_danger(), 100.0 * tracked.false_danger(), tracked_frames,
      tracked_reports.size(), std::sqrt(tilt_sq / n), tilt_max, roll_max, height_max * 1000.0);
  EXPECT_GT(fixed.false_danger(), 0.10) << "the motion is too weak to test anything";
  EXPECT_LE(tracked.false_danger(), 0.02);
  EXPECT_LT(std::sqrt(tilt_sq / n), 0.5);
  EXPECT_LT(tilt_max, 1.5);
  EXPECT_LT(roll_max, 1.0);
  EXPECT_LT(height_max, 0.01);
  EXPECT_GT(tracked_frames, static_cast<int>(tracked_reports.size() * 9 / 10));
}

TEST(GroundWalks, DropOffsAreFoundThroughTheMotion) {
  for (const char* preset : {"curb-12cm-walking", "stairs-down-walking"}) {
    const fs::path walk = generated_walk(preset, 640, 480);
    const Rates fixed = rates(walk, replay_walk(walk, fixed_mount()));
    const Rates tracked = rates(walk, replay_walk(walk, Config{}));
    std::printf(
        "%-20s danger recall %.3f tracked (%.3f fixed), false danger %.3f tracked (%.3f fixed)\n",
        preset, tracked.recall(), fixed.recall(), tracked.false_danger(), fixed.false_danger());
    EXPECT_GE(tracked.recall(), 0.95) << preset;
    EXPECT_LE(tracked.false_danger(), 0.02) << preset;
  }
}

// Tilt error of the tracked pose against the truth, over the frames a predicate picks.
struct PoseError {
  double rms_deg = 0.0, max_deg = 0.0;
  int frames = 0;
};
template <typename Pick>
PoseError tilt_error(const fs::path& walk, const std::vector<HazardReport>& reports, Pick pick) {
  const std::map<std::int64_t, Mount> truth = read_true_mounts(walk);
  PoseError e;
  double sum_sq = 0.0;
  for (const HazardReport& r : reports) {
    if (!pick(r)) {
      continue;
    }
    const double error = r.ground.mount.tilt_deg - truth.at(r.t_ns).tilt_deg;
    sum_sq += error * error, ++e.frames;
    e.max_deg = std::max(e.max_deg, std::abs(error));
  }
  e.rms_deg = e.frames ? std::sqrt(sum_sq / e.frames) : 0.0;
  return e;
}

// A bare stretch of floor (no texture at all, a polished tile) 1.2 m long: while the
// fit's region lies on it no floor is found and the pose is predicted for about half a
// second at a time. The walk's IMU carries it; without it the gait model does, which
// misses the bump that falls there.
TEST(GroundWalks, TheGyroscopeCarriesThePoseOverABareFloor) {
  scenegen::Scene scene = scenegen::preset("flat-floor-walking");
  scenegen::set_resolution(scene, 320, 240);
  scene.render.low_texture.push_back({scenegen::RegionSpace::kWorld, -3.0, 3.0, 4.0, 5.2, 0.0});
  const fs::path walk = generated_scene(scene, "flat-floor-walking-bare-patch-320x240");
  Config no_gyro;
  no_gyro.ground.use_gyro = false;
  const std::vector<HazardReport> with = replay_walk(walk, Config{});
  const std::vector<HazardReport> without = replay_walk(walk, no_gyro);
  ASSERT_EQ(with.size(), without.size());
  // The frames predicted in both runs, and after the first second every frame.
  std::set<std::uint64_t> predicted;
  for (std::size_t i = 0; i < with.size(); ++i) {
    if (with[i].ground.state == GroundState::kPredicted &&
        without[i].ground.state == GroundState::kPredicted) {
      predicted.insert(with[i].frame_index);
    }
  }
  const auto in_gap = [&](const HazardReport& r) { return predicted.count(r.frame_index) > 0; };
  const auto settled = [](const HazardReport& r) { return r.frame_index >= 20; };
  const PoseError gap_gyro = tilt_error(walk, with, in_gap);
  const PoseError gap_gait = tilt_error(walk, without, in_gap);
  const PoseError all_gyro = tilt_error(walk, with, settled);
  const PoseError all_gait = tilt_error(walk, without, settled);
  const Rates rates_gyro = rates(walk, with), rates_gait = rates(walk, without);
  std::printf(
      "bare floor, %d frames predicted: tilt error RMS %.2f deg (max %.2f) with the gyroscope, "
      "%.2f (max %.2f) with the gait model; whole walk RMS %.2f (max %.2f) against %.2f (max "
      "%.2f); false danger %.3f against %.3f\n",
      gap_gyro.frames, gap_gyro.rms_deg, gap_gyro.max_deg, gap_gait.rms_deg, gap_gait.max_deg,
      all_gyro.rms_deg, all_gyro.max_deg, all_gait.rms_deg, all_gait.max_deg,
      rates_gyro.false_danger(), rates_gait.false_danger());
  EXPECT_GE(gap_gyro.frames, 8) << "the bare floor no longer hides the ground";
  EXPECT_TRUE(
      std::any_of(with.begin(), with.end(), [](const HazardReport& r) { return r.ground.gyro; }));
  EXPECT_LT(gap_gyro.rms_deg, 0.5);
  EXPECT_LT(gap_gyro.rms_deg, gap_gait.rms_deg);
  EXPECT_LE(all_gyro.max_deg, all_gait.max_deg);
  EXPECT_LE(rates_gyro.false_danger(), 0.02);
}

// The cue changes the arbiter makes over a walk's reports, with their times from the start.
std::vector<std::pair<double, Cue>> cue_changes(const std::vector<HazardReport>& reports) {
  Arbiter arbiter(Config{}.arbiter);
  std::vector<std::pair<double, Cue>> changes;
  for (const HazardReport& r : reports) {
    if (const auto event = arbiter.update(r, r.t_mono_ns)) {
      changes.emplace_back(static_cast<double>(event->t_ns - reports.front().t_ns) / 1e9,
                           event->cue);
    }
  }
  return changes;
}

TEST(GroundWalks, TheDemoWalkWithMotionGivesTheSameWarnings) {
  const auto still = cue_changes(replay_walk(generated_walk("demo-walk", 640, 480), Config{}));
  const auto moving =
      cue_changes(replay_walk(generated_walk("demo-walk-walking", 640, 480), Config{}));
  for (const auto& [t, cue] : moving) {
    std::printf("with motion: cue %-8s at %6.2f s\n", std::string(to_string(cue)).c_str(), t);
  }
  ASSERT_EQ(moving.size(), still.size());
  for (std::size_t i = 0; i < still.size(); ++i) {
    EXPECT_EQ(moving[i].second, still[i].second) << "cue " << i;
    EXPECT_NEAR(moving[i].first, still[i].first, 0.3) << "cue " << i;
  }
}

}  // namespace
}  // namespace stepguard::testing
