#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "alerts/arbiter.h"

namespace stepguard::arbiter_obstacle_test {
namespace {

constexpr std::int64_t kFrameNs = 50'000'000;  // 20 Hz
// Frame times start here: a staircase model at time 0 is one never made.
constexpr std::int64_t kStartNs = 1'000'000'000;

// One frame: a drop-off state, and an obstacle at distance_m in sector `sector` of three
// (none when distance_m < 0).
struct Frame {
  DropOffState state = DropOffState::kSafe;
  double obstacle_m = -1.0;
  int sector = 1;
  StairDirection stairs = StairDirection::kNone;  // a staircase 1.5 m ahead, 3 steps
};

HazardReport report_of(const Frame& f, std::int64_t t_ns) {
  HazardReport r;
  r.t_ns = r.t_mono_ns = t_ns;
  r.dropoff.state = f.state;
  r.obstacles.sectors = 3;
  for (int s = 0; s < 3; ++s) {  // the default 36 degrees
    r.obstacles.sector[static_cast<std::size_t>(s)].bearing_min_deg = -18.0 + 12.0 * s;
    r.obstacles.sector[static_cast<std::size_t>(s)].bearing_max_deg = -6.0 + 12.0 * s;
  }
  if (f.obstacle_m >= 0.0) {
    r.obstacles.nearest = f.sector;
    r.obstacles.sector[static_cast<std::size_t>(f.sector)].distance_m = f.obstacle_m;
    r.obstacles.clusters = 1;
  }
  r.staircase.t_ns = t_ns;  // a fresh model each frame
  if (f.stairs != StairDirection::kNone) {
    r.staircase.direction = f.stairs;
    r.staircase.steps = 3;
    r.staircase.distance_m = 1.5;
    r.staircase.bearing_deg = -12.0;
  }
  return r;
}

// Feeds frames at 20 Hz; returns the cue after each and keeps the last event.
std::vector<Cue> drive(Arbiter& arbiter, const std::vector<Frame>& frames, std::int64_t* t_ns,
                       std::optional<CueEvent>* last = nullptr) {
  std::vector<Cue> cues;
  for (const Frame& f : frames) {
    if (auto event = arbiter.update(report_of(f, *t_ns), *t_ns + 1'000'000); event && last) {
      *last = event;
    }
    cues.push_back(arbiter.cue());
    *t_ns += kFrameNs;
  }
  return cues;
}

std::vector<Frame> repeat(const Frame& f, int n) {
  return std::vector<Frame>(static_cast<std::size_t>(n), f);
}

constexpr auto S = DropOffState::kSafe;
constexpr auto W = DropOffState::kWarning;
constexpr auto U = DropOffState::kUnknown;
constexpr auto D = DropOffState::kDanger;

TEST(ArbiterObstacle, AnObstacleInsideTheSafetyDistanceIsToldWithItsDistanceAndSide) {
  Arbiter arbiter(ArbiterParams{});  // 3 of 5, 2 m
  std::int64_t t = kStartNs;
  std::optional<CueEvent> event;
  const auto cues = drive(arbiter, repeat({S, 1.6, 0}, 3), &t, &event);
  EXPECT_EQ(cues[1], Cue::kNone);
  EXPECT_EQ(cues[2], Cue::kObstacle);
  ASSERT_TRUE(event);
  EXPECT_EQ(event->cue, Cue::kObstacle);
  EXPECT_DOUBLE_EQ(event->distance_m, 1.6);
  EXPECT_EQ(event->side, Side::kLeft);
}

TEST(ArbiterObstacle, BeyondTheSafetyDistanceIsNotTold) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = kStartNs;
  for (const Cue c : drive(arbiter, repeat({S, 2.4, 1}, 10), &t)) {
    EXPECT_EQ(c, Cue::kNone);
  }
  ArbiterParams far;
  far.obstacle_distance_m = 3.0;
  Arbiter wider(far);
  EXPECT_EQ(drive(wider, repeat({S, 2.4, 1}, 3), &t).back(), Cue::kObstacle);
}

TEST(ArbiterObstacle, OneFrameOfAnObstacleRaisesNothingAndOneMissingFrameDropsNothing) {
  ArbiterParams params;
  params.hold_s = 0.3;
  Arbiter arbiter(params);
  std::int64_t t = kStartNs;
  for (const Cue c : drive(arbiter, {{S}, {S, 1.0}, {S}, {S}, {S, 1.0}, {S}, {S}}, &t)) {
    EXPECT_EQ(c, Cue::kNone);
  }
  drive(arbiter, repeat({S, 1.0}, 5), &t);
  ASSERT_EQ(arbiter.cue(), Cue::kObstacle);
  for (const Cue c : drive(arbiter, {{S}, {S, 1.0}, {S}, {S, 1.0}}, &t)) {
    EXPECT_EQ(c, Cue::kObstacle);
  }
  // Gone for good: released after the hold time and release_m clean frames.
  const auto cues = drive(arbiter, repeat({S}, 20), &t);
  EXPECT_EQ(cues.back(), Cue::kNone);
}

TEST(ArbiterObstacle, ADropOffIsToldAboveAnObstacleAndTheObstacleAfterIt) {
  ArbiterParams params;
  params.hold_s = 0.0;
  Arbiter arbiter(params);
  std::int64_t t = kStartNs;
  drive(arbiter, repeat({S, 1.2, 2}, 5), &t);
  ASSERT_EQ(arbiter.cue(), Cue::kObstacle);
  std::optional<CueEvent> event;
  drive(arbiter, repeat({W, 1.2, 2}, 3), &t, &event);
  EXPECT_EQ(arbiter.cue(), Cue::kWarning);
  EXPECT_EQ(event->previous, Cue::kObstacle);
  // The edge passes (the user turned); the box is still there and is told again.
  drive(arbiter, repeat({S, 1.2, 2}, 8), &t, &event);
  EXPECT_EQ(arbiter.cue(), Cue::kObstacle);
  EXPECT_EQ(event->side, Side::kRight);
}

TEST(ArbiterObstacle, AWallFillingTheViewIsAnObstacleBeforeTheWindowGoesBlind) {
  // Depth of the floor bands unreadable, but something stands 0.8 m ahead: told as an
  // obstacle, and once the floor has been unseen for fault_after_s, as a fault (the
  // device cannot see whether the floor drops beside the wall).
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = kStartNs;
  const auto cues = drive(arbiter, repeat({U, 0.8, 1}, 30), &t);
  EXPECT_EQ(cues[2], Cue::kObstacle);
  EXPECT_EQ(cues[15], Cue::kObstacle);
  EXPECT_EQ(cues.back(), Cue::kFault);
}

TEST(ArbiterObstacle, StandingStillBeforeAnObstacleIsToldQuietly) {
  ArbiterParams params;
  params.still_after_s = 1.0;
  Arbiter arbiter(params);
  std::int64_t t = kStartNs;
  bool quiet = false;
  for (int i = 0; i < 40; ++i) {
    HazardReport r = report_of({S, 1.0, 1}, t);
    r.ground.gait = GaitState::kStill;
    if (auto e = arbiter.update(r, t)) {
      quiet = e->quiet;
    }
    t += kFrameNs;
  }
  EXPECT_EQ(arbiter.cue(), Cue::kObstacle);
  EXPECT_TRUE(quiet);
}

TEST(ArbiterStairs, AStaircaseIsToldAboveItsRisersAsObstaclesAndBelowADropOff) {
  ArbiterParams params;
  params.hold_s = 0.0;
  Arbiter arbiter(params);
  std::int64_t t = kStartNs;
  const auto up = StairDirection::kUp;
  drive(arbiter, repeat({S, 1.4, 1}, 5), &t);
  ASSERT_EQ(arbiter.cue(), Cue::kObstacle);
  std::optional<CueEvent> event;
  drive(arbiter, repeat({S, 1.4, 1, up}, 3), &t, &event);
  EXPECT_EQ(arbiter.cue(), Cue::kStairs);
  ASSERT_TRUE(event);
  EXPECT_EQ(event->stairs, up);
  EXPECT_EQ(event->steps, 3);
  EXPECT_DOUBLE_EQ(event->distance_m, 1.5);
  EXPECT_EQ(event->side, Side::kLeft);
  drive(arbiter, repeat({W, 1.4, 1, up}, 3), &t);
  EXPECT_EQ(arbiter.cue(), Cue::kWarning);
  // Beyond stairs_distance_m a staircase is not news yet.
  Arbiter far(params);
  HazardReport r = report_of({S, -1.0, 1, up}, 0);
  r.staircase.distance_m = 3.5;
  for (int i = 0; i < 5; ++i) {
    r.t_ns = r.t_mono_ns = r.staircase.t_ns = kStartNs + i * kFrameNs;
    far.update(r, r.t_ns);
  }
  EXPECT_EQ(far.cue(), Cue::kNone);
}

TEST(ArbiterStairs, AStaircaseModelledEveryOtherFrameIsConfirmedByThreeModels) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = kStartNs;
  StaircaseModel up;
  up.direction = StairDirection::kUp;
  up.steps = 3;
  up.distance_m = 1.5;
  int confirmed_at = -1;
  for (int i = 0; i < 10 && confirmed_at < 0; ++i) {
    HazardReport r = report_of({S}, t);
    r.staircase = up;
    r.staircase.t_ns =
        kStartNs + (i / 2) * 2 * kFrameNs;  // modelled on even frames, carried on odd
    arbiter.update(r, t);
    if (arbiter.cue() == Cue::kStairs) {
      confirmed_at = i;
    }
    t += kFrameNs;
  }
  EXPECT_EQ(confirmed_at, 4) << "the third model, on frame 4";
}

TEST(ArbiterStairs, ASingleStepDownIsLeftToTheDropOffCues) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = kStartNs;
  HazardReport r = report_of({S, -1.0, 1, StairDirection::kDown}, 0);
  r.staircase.steps = 1;  // a curb
  for (int i = 0; i < 6; ++i) {
    r.t_ns = r.t_mono_ns = r.staircase.t_ns = t;
    arbiter.update(r, t);
    t += kFrameNs;
  }
  EXPECT_EQ(arbiter.cue(), Cue::kNone);
  r.staircase.steps = 2;  // a flight
  for (int i = 0; i < 3; ++i) {
    r.t_ns = r.t_mono_ns = r.staircase.t_ns = t;
    arbiter.update(r, t);
    t += kFrameNs;
  }
  EXPECT_EQ(arbiter.cue(), Cue::kStairs);
}

TEST(ArbiterStairs, PossibleStairsSeenOnlyInTheImageAreToldWhileTheFloorIsUnreadable) {
  // The matcher cannot read the floor (low texture), the image shows stair edges: the user
  // hears "possible stairs" before the window's blindness becomes a fault, never "safe".
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = kStartNs;
  std::optional<CueEvent> event;
  const auto cues = drive(arbiter, repeat({U, -1.0, 1, StairDirection::kPossible}, 30), &t, &event);
  EXPECT_EQ(cues[2], Cue::kStairs);
  EXPECT_EQ(cues.back(), Cue::kFault);
  for (std::size_t i = 2; i < cues.size(); ++i) {
    EXPECT_NE(cues[i], Cue::kNone) << "frame " << i << ": told as nothing ahead";
  }
}

TEST(ArbiterObstacle, AnUnreadableFloorWithAnObstacleNeverLowersADanger) {
  // Depth of the floor gone after a danger, a box and stair edges still seen: the danger
  // is held (it outranks the fault: it is evidence of a real edge), never told as less.
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = kStartNs;
  drive(arbiter, repeat({D}, 5), &t);
  ASSERT_EQ(arbiter.cue(), Cue::kDanger);
  const auto cues = drive(arbiter, repeat({U, 1.0, 1, StairDirection::kPossible}, 30), &t);
  for (const Cue c : cues) {
    EXPECT_EQ(c, Cue::kDanger) << to_string(c);
  }
}

TEST(ArbiterObstacle, SectorsMapToTheSidesByTheirMiddle) {
  // The middle 12 degrees are ahead.
  const auto sectors = [](int n, double field_deg) {
    ObstacleReport r;
    r.sectors = n;
    for (int s = 0; s < n; ++s) {
      auto& sector = r.sector[static_cast<std::size_t>(s)];
      sector.bearing_min_deg = -field_deg / 2 + s * field_deg / n;
      sector.bearing_max_deg = sector.bearing_min_deg + field_deg / n;
      sector.distance_m = 1.0;
    }
    return r;
  };
  ObstacleReport five = sectors(5, 50.0);  // middles -20, -10, 0, 10, 20
  for (const auto& [sector, side] :
       {std::pair{0, Side::kLeft}, std::pair{1, Side::kLeft}, std::pair{2, Side::kCentre},
        std::pair{3, Side::kRight}, std::pair{4, Side::kRight}}) {
    five.nearest = sector;
    EXPECT_EQ(nearest_obstacle(five, 2.0).side, side) << sector;
  }
  ObstacleReport two = sectors(2, 36.0);  // no middle sector: left and right
  two.nearest = 1;
  EXPECT_EQ(nearest_obstacle(two, 2.0).side, Side::kRight);
  ObstacleReport one = sectors(1, 36.0);
  one.nearest = 0;
  one.sector[0].distance_m = 1.5;
  EXPECT_EQ(nearest_obstacle(one, 2.0).side, Side::kCentre);
  EXPECT_LT(nearest_obstacle(one, 1.0).distance_m, 0.0);
}

TEST(ArbiterStairs, AStaircaseThatTurnsOutToGoTheOtherWayIsToldAnew) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = kStartNs;
  drive(arbiter, repeat({S, -1.0, 1, StairDirection::kPossible}, 4), &t);
  ASSERT_EQ(arbiter.cue(), Cue::kStairs);
  std::optional<CueEvent> event;
  drive(arbiter, repeat({S, -1.0, 1, StairDirection::kUp}, 1), &t, &event);
  ASSERT_TRUE(event);
  EXPECT_TRUE(event->retold);
  EXPECT_EQ(event->stairs, StairDirection::kUp);
  event.reset();
  drive(arbiter, repeat({S, -1.0, 1, StairDirection::kUp}, 5), &t, &event);
  EXPECT_FALSE(event) << "told once";
}

TEST(ArbiterStairs, AModelCarriedOverSkippedFramesVotesOnce) {
  // The staircase model runs every 4th frame; one spurious detection carried over the
  // frames after it must not confirm a cue by itself.
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = kStartNs;
  StaircaseModel once;
  once.direction = StairDirection::kUp;
  once.steps = 2;
  once.distance_m = 1.5;
  once.t_ns = kStartNs;
  for (int i = 0; i < 12; ++i) {
    HazardReport r = report_of({S}, t);
    if (i < 4) {
      r.staircase = once;  // detected at frame 0, carried to frame 3
    } else {
      r.staircase = StaircaseModel{};  // none from frame 4 on, carried likewise
      r.staircase.t_ns = kStartNs + (i / 4) * 4 * kFrameNs;
    }
    arbiter.update(r, t);
    EXPECT_NE(arbiter.cue(), Cue::kStairs) << "frame " << i;
    t += kFrameNs;
  }
}

}  // namespace
}  // namespace stepguard::arbiter_obstacle_test
