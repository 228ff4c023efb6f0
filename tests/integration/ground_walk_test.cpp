// Walks carried with a body-worn rig's motion (tilt +-5 deg at the step frequency, roll
// +-2 deg, 1.5 cm bob, bumps): the ground tracker must keep the classifier's floor where
// it is, where the fixed mount of the seed paper calls the swinging floor a drop-off
// (robotic-sensing-partially-sighted.txt, sections 2 and 3.2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "alerts/arbiter.h"
#include "walk_fixture.h"

namespace stepguard::testing {
namespace {

namespace fs = std::filesystem;

// ground_truth/mount.csv: the rig's true pose over the floor, per frame.
std::map<std::int64_t, Mount> read_mounts(const fs::path& walk) {
  std::ifstream in(walk / "ground_truth" / "mount.csv");
  EXPECT_TRUE(in) << walk << ": no ground_truth/mount.csv";
  std::map<std::int64_t, Mount> mounts;
  std::string row;
  while (std::getline(in, row)) {
    if (row.empty() || row[0] == '#') {
      continue;
    }
    std::istringstream cells(row);
    std::int64_t t = 0;
    Mount m;
    char comma = 0;
    cells >> t >> comma >> m.camera_height_m >> comma >> m.tilt_deg >> comma >> m.roll_deg;
    mounts[t] = m;
  }
  return mounts;
}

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
  const std::map<std::int64_t, Mount> truth = read_mounts(walk);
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
