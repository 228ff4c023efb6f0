#include "alerts/arbiter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <vector>

namespace stepguard::arbiter_test {
namespace {

constexpr std::int64_t kFrameNs = 50'000'000;  // 20 Hz

// Feeds states at 20 Hz and returns the cue after each frame.
std::vector<Cue> drive(Arbiter& arbiter, const std::vector<DropOffState>& states,
                       std::int64_t* t_ns) {
  std::vector<Cue> cues;
  for (DropOffState s : states) {
    HazardReport r;
    r.t_ns = *t_ns;
    r.t_mono_ns = *t_ns;
    r.dropoff.state = s;
    arbiter.update(r, *t_ns + 1'000'000);
    cues.push_back(arbiter.cue());
    *t_ns += kFrameNs;
  }
  return cues;
}

constexpr auto S = DropOffState::kSafe;
constexpr auto W = DropOffState::kWarning;
constexpr auto D = DropOffState::kDanger;
constexpr auto U = DropOffState::kUnknown;

TEST(Arbiter, OneNoisyFrameRaisesNothing) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = 0;
  const auto cues = drive(arbiter, {S, S, S, D, S, S, S, D, S, S}, &t);
  for (Cue c : cues) {
    EXPECT_EQ(c, Cue::kNone);
  }
}

TEST(Arbiter, DangerRaisesAfterKOfN) {
  Arbiter arbiter(ArbiterParams{});  // 3 of 5
  std::int64_t t = 0;
  const auto cues = drive(arbiter, {S, S, D, D, S, D}, &t);
  EXPECT_EQ(cues[4], Cue::kNone);
  EXPECT_EQ(cues[5], Cue::kDanger);
}

TEST(Arbiter, WarningCountsDangerFramesToo) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = 0;
  const auto cues = drive(arbiter, {W, D, W}, &t);
  EXPECT_EQ(cues[2], Cue::kWarning);
}

TEST(Arbiter, OneCleanFrameDoesNotClearADanger) {
  ArbiterParams params;
  params.hold_s = 0.5;
  Arbiter arbiter(params);
  std::int64_t t = 0;
  drive(arbiter, {D, D, D, D}, &t);
  ASSERT_EQ(arbiter.cue(), Cue::kDanger);
  const auto cues = drive(arbiter, {S, D, S, S, S}, &t);
  for (Cue c : cues) {
    EXPECT_EQ(c, Cue::kDanger);
  }
}

TEST(Arbiter, DangerClearsAfterTheHoldTime) {
  ArbiterParams params;
  params.hold_s = 0.5;
  Arbiter arbiter(params);
  std::int64_t t = 0;
  drive(arbiter, {D, D, D, D, D}, &t);
  // Safe from now on: the window stops confirming danger after 3 safe frames (t = +100 ms),
  // and the cue is released 0.5 s after the last confirmation.
  const auto cues = drive(arbiter, std::vector<DropOffState>(20, S), &t);
  int cleared_at = -1;
  for (int i = 0; i < 20; ++i) {
    if (cues[static_cast<std::size_t>(i)] == Cue::kNone) {
      cleared_at = i;
      break;
    }
  }
  EXPECT_GE(cleared_at, 10);  // not before 0.5 s
  EXPECT_LE(cleared_at, 13);  // and not much after
}

TEST(Arbiter, DangerEscalatesAWarningAtOnce) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = 0;
  drive(arbiter, {W, W, W, W}, &t);
  ASSERT_EQ(arbiter.cue(), Cue::kWarning);
  const auto cues = drive(arbiter, {D, D, D}, &t);
  EXPECT_EQ(cues[2], Cue::kDanger);
}

TEST(Arbiter, BlindnessBecomesAFaultAndRecovers) {
  ArbiterParams params;
  params.fault_after_s = 1.0;
  params.hold_s = 0.2;
  Arbiter arbiter(params);
  std::int64_t t = 0;
  drive(arbiter, {S, S, S}, &t);
  const auto blind = drive(arbiter, std::vector<DropOffState>(25, U), &t);
  EXPECT_EQ(blind[15], Cue::kNone);   // 0.8 s blind: not yet
  EXPECT_EQ(blind[24], Cue::kFault);  // 1.2 s blind
  const auto back = drive(arbiter, std::vector<DropOffState>(12, S), &t);
  EXPECT_EQ(back[1], Cue::kFault);  // one good frame is not recovery
  EXPECT_EQ(back[11], Cue::kNone);
}

TEST(Arbiter, DangerAmidDepthDropoutsIsStillRaised) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = 0;
  // Only two frames in five can be read near the edge, and both see the drop.
  const auto cues = drive(arbiter, {D, U, U, D, U, U, D, U, U, D}, &t);
  EXPECT_EQ(cues.back(), Cue::kDanger);
}

TEST(Arbiter, AMostlyBlindDeviceFaultsEvenWithOccasionalReadableFrames) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = 0;
  drive(arbiter, {S, S, S, S, S}, &t);
  std::vector<DropOffState> mostly_blind;
  for (int i = 0; i < 100; ++i) {
    mostly_blind.push_back(i % 4 == 0 ? S : U);  // 75% unknown for 5 s
  }
  const auto cues = drive(arbiter, mostly_blind, &t);
  EXPECT_EQ(cues.back(), Cue::kFault);
}

TEST(Arbiter, FramesThatStopComingRaiseAFaultAndRecoveryNeedsAFreshWindow) {
  ArbiterParams params;
  params.fault_after_s = 1.0;
  Arbiter arbiter(params);
  std::int64_t t = 0;
  drive(arbiter, {D, D, D, D}, &t);
  ASSERT_EQ(arbiter.cue(), Cue::kDanger);
  EXPECT_FALSE(arbiter.frames_stopped(900'000'000, 0).has_value());
  const auto fault = arbiter.frames_stopped(1'100'000'000, 0);
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->cue, Cue::kFault);
  EXPECT_EQ(fault->previous, Cue::kDanger);
  EXPECT_FALSE(arbiter.frames_stopped(2'000'000'000, 0).has_value());  // told once
  // Frames come back: the old danger frames no longer count; three safe ones clear it.
  const auto cues = drive(arbiter, {S, S, S}, &t);
  EXPECT_EQ(cues[1], Cue::kFault);
  EXPECT_EQ(cues[2], Cue::kNone);
}

TEST(Arbiter, ALostCameraIsAFaultAtOnceAndClearsOnFreshFrames) {
  Arbiter arbiter(ArbiterParams{});  // fault_after_s 1.0: a silence alone would wait
  std::int64_t t = 0;
  drive(arbiter, {S, S, S, S}, &t);
  ASSERT_EQ(arbiter.cue(), Cue::kNone);
  EXPECT_FALSE(arbiter.frames_stopped(100'000'000, 0).has_value());
  const auto fault = arbiter.source_lost(100'000'000, 0);
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->cue, Cue::kFault);
  EXPECT_EQ(fault->previous, Cue::kNone);
  EXPECT_FALSE(arbiter.source_lost(200'000'000, 0).has_value());  // told once
  const auto cues = drive(arbiter, {S, S, S}, &t);
  EXPECT_EQ(cues[1], Cue::kFault);
  EXPECT_EQ(cues[2], Cue::kNone);
}

// Feeds frames of one state and grey level at 20 Hz until the cue changes (unknown frames:
// until the fault); returns the event.
std::optional<CueEvent> blind_until_fault(Arbiter& arbiter, double mean_grey, std::int64_t* t_ns,
                                          DropOffState state = DropOffState::kUnknown) {
  for (int i = 0; i < 40; ++i) {
    HazardReport r;
    r.t_ns = *t_ns;
    r.t_mono_ns = *t_ns;
    r.dropoff.state = state;
    r.mean_grey = mean_grey;
    *t_ns += kFrameNs;
    if (auto event = arbiter.update(r, r.t_ns)) {
      return event;
    }
  }
  return std::nullopt;
}

TEST(Arbiter, EachFaultSaysWhy) {
  struct Case {
    double mean_grey;
    FaultKind kind;
  };
  // Dark frames (grey level 8 of 255, below the default 20): too dark, which the user can
  // act on. A lit scene the matcher cannot read, or a depth camera (no grey level, -1):
  // cannot see. A level exactly at the threshold is not dark.
  for (const Case c : {Case{8.0, FaultKind::kTooDark}, Case{120.0, FaultKind::kCannotSee},
                       Case{-1.0, FaultKind::kCannotSee}, Case{20.0, FaultKind::kCannotSee}}) {
    Arbiter arbiter(ArbiterParams{});
    std::int64_t t = 0;
    drive(arbiter, {S, S, S}, &t);
    const auto fault = blind_until_fault(arbiter, c.mean_grey, &t);
    ASSERT_TRUE(fault.has_value()) << c.mean_grey;
    EXPECT_EQ(fault->cue, Cue::kFault) << c.mean_grey;
    EXPECT_EQ(fault->fault, c.kind) << c.mean_grey;
    EXPECT_EQ(arbiter.fault(), c.kind) << c.mean_grey;
  }
  Arbiter off([] {
    ArbiterParams p;
    p.dark_grey_level = 0.0;  // darkness never told
    return p;
  }());
  std::int64_t t = 0;
  const auto fault = blind_until_fault(off, 0.0, &t);
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->fault, FaultKind::kCannotSee);
}

TEST(Arbiter, DarkFramesAreNotReadEvenWhenTheyCallForADanger) {
  // The matcher's disparities in the dark are noise, and noise reads as drop-offs: a dark
  // frame calling for a danger must not raise one (nor say "safe"); the user is told it
  // is too dark instead.
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = 0;
  drive(arbiter, {S, S, S}, &t);
  const auto event = blind_until_fault(arbiter, 6.0, &t, D);
  ASSERT_TRUE(event.has_value());
  EXPECT_EQ(event->cue, Cue::kFault);
  EXPECT_EQ(event->fault, FaultKind::kTooDark);
}

TEST(Arbiter, AWindowMostlyLitIsNotTooDark) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = 0;
  drive(arbiter, {S, S, S}, &t);
  // A flicker of dark frames (one in four) among lit blind ones: not "too dark".
  std::optional<CueEvent> fault;
  for (int i = 0; i < 40 && !fault; ++i) {
    HazardReport r;
    r.t_ns = r.t_mono_ns = t;
    r.mean_grey = i % 4 == 0 ? 5.0 : 90.0;
    fault = arbiter.update(r, t);
    t += kFrameNs;
  }
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->fault, FaultKind::kCannotSee);
}

TEST(Arbiter, CamerasGoneDuringABlindFaultAreToldAsTheCamerasFault) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = 0;
  drive(arbiter, {S, S, S}, &t);
  ASSERT_EQ(blind_until_fault(arbiter, 5.0, &t)->fault, FaultKind::kTooDark);
  const auto lost = arbiter.source_lost(100'000'000, t);
  ASSERT_TRUE(lost.has_value());
  EXPECT_EQ(lost->cue, Cue::kFault);
  EXPECT_EQ(lost->previous, Cue::kFault);
  EXPECT_EQ(lost->fault, FaultKind::kCamera);
  EXPECT_FALSE(arbiter.source_lost(200'000'000, t).has_value());  // told once
  // Stopped frames while the cameras are gone say nothing new.
  EXPECT_FALSE(arbiter.frames_stopped(2'000'000'000, t).has_value());
  EXPECT_EQ(arbiter.fault(), FaultKind::kCamera);
  // Recovery clears the kind with the fault.
  drive(arbiter, {S, S, S}, &t);
  EXPECT_EQ(arbiter.cue(), Cue::kNone);
  EXPECT_EQ(arbiter.fault(), FaultKind::kNone);
}

TEST(Arbiter, StoppedFramesAreAStallFault) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = 0;
  drive(arbiter, {S, S, S}, &t);
  const auto fault = arbiter.frames_stopped(1'500'000'000, t);
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->fault, FaultKind::kStalled);
  // Hazard cues carry no fault kind.
  Arbiter other(ArbiterParams{});
  std::int64_t t2 = 0;
  drive(other, {D, D, D}, &t2);
  EXPECT_EQ(other.fault(), FaultKind::kNone);
}

// Table-driven: a state sequence and the cue after each frame (N none, W warning,
// D danger, F fault), at 20 Hz with the default window (3 of 5).
struct ArbiterCase {
  const char* name;
  double hold_s;
  int release_m;
  std::vector<DropOffState> states;
  const char* cues;
};

Cue cue_of(char c) {
  switch (c) {
    case 'W':
      return Cue::kWarning;
    case 'D':
      return Cue::kDanger;
    case 'F':
      return Cue::kFault;
    default:
      return Cue::kNone;
  }
}

TEST(Arbiter, RaisesAndReleasesAsTheTableSays) {
  const std::vector<ArbiterCase> cases = {
      // Once k frames can be read, k of them must call for danger.
      {"k of n", 0.0, 1, {S, D, D, D}, "NNND"},
      // With release_m 1 a danger drops at the first frame the window stops confirming it.
      {"release at once", 0.0, 1, {D, D, D, S, S, D, S, S, S}, "NDDDDDNNN"},
      // With release_m 3 it waits for three clean frames in a row; the danger frame in
      // the middle starts the count again.
      {"release after three clean", 0.0, 3, {D, D, D, S, S, D, S, S, S}, "NDDDDDDDN"},
      // An unreadable frame breaks the count: only readable frames say the floor is clear.
      {"unknown is not clean", 0.0, 3, {D, D, D, S, S, D, S, U, S, S, S}, "NDDDDDDDDDN"},
      // A warning is lowered the same way, and escalation is never delayed.
      {"warning then danger", 0.0, 3, {W, W, W, D, D, D, S, S, S, S}, "NWWWWDDDNN"},
      // The hold time still applies: 0.3 s (6 frames) after the last confirmation.
      {"hold and release", 0.3, 3, {D, D, D, S, S, S, S, S, S, S, S, S}, "NDDDDDDDDDNN"},
  };
  for (const ArbiterCase& c : cases) {
    ArbiterParams params;
    params.hold_s = c.hold_s;
    params.release_m = c.release_m;
    Arbiter arbiter(params);
    std::int64_t t = 0;
    const std::vector<Cue> cues = drive(arbiter, c.states, &t);
    ASSERT_EQ(cues.size(), std::string(c.cues).size()) << c.name;
    for (std::size_t i = 0; i < cues.size(); ++i) {
      EXPECT_EQ(cues[i], cue_of(c.cues[i])) << c.name << ", frame " << i;
    }
  }
}

TEST(Arbiter, FlappingInputDoesNotFlapTheCue) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = 0;
  std::vector<DropOffState> flapping;
  for (int i = 0; i < 60; ++i) {
    flapping.push_back(i % 2 == 0 ? S : W);
  }
  const auto cues = drive(arbiter, flapping, &t);
  int changes = 0;
  for (std::size_t i = 1; i < cues.size(); ++i) {
    changes += cues[i] != cues[i - 1];
  }
  EXPECT_LE(changes, 1);
}

TEST(Arbiter, EventsCarryFrameAndLatency) {
  Arbiter arbiter(ArbiterParams{});
  HazardReport r;
  r.dropoff.state = D;
  r.dropoff.distance_m = 0.8;
  std::optional<CueEvent> event;
  for (std::uint64_t i = 0; i < 5 && !event; ++i) {
    r.frame_index = i;
    r.t_ns = static_cast<std::int64_t>(i) * kFrameNs;
    r.t_mono_ns = 1000 + r.t_ns;
    r.dropoff.state = i == 0 ? S : D;
    event = arbiter.update(r, r.t_mono_ns + 7'000'000);
  }
  ASSERT_TRUE(event.has_value());
  EXPECT_EQ(event->cue, Cue::kDanger);
  EXPECT_EQ(event->previous, Cue::kNone);
  EXPECT_EQ(event->frame_index, 3U);  // the third danger frame: 3 of the window
  EXPECT_EQ(event->latency_ns, 7'000'000);
  EXPECT_DOUBLE_EQ(event->distance_m, 0.8);
}

// Feeds a state with a gait and an edge distance for seconds at 20 Hz; returns the events.
std::vector<CueEvent> hold(Arbiter& arbiter, DropOffState state, GaitState gait, double distance_m,
                           double seconds, std::int64_t* t_ns, double approach_mps = 0.0) {
  std::vector<CueEvent> events;
  for (double t = 0.0; t < seconds; t += 0.05) {
    HazardReport r;
    r.t_ns = *t_ns;
    r.t_mono_ns = *t_ns;
    r.dropoff.state = state;
    r.dropoff.distance_m = distance_m - approach_mps * t;
    r.ground.gait = gait;
    if (const auto e = arbiter.update(r, *t_ns)) {
      events.push_back(*e);
    }
    *t_ns += kFrameNs;
  }
  return events;
}

TEST(Arbiter, StandingStillBeforeAToldDangerHoldsItQuietlyUntilTheUserMoves) {
  ArbiterParams params;
  params.still_after_s = 2.0;
  Arbiter arbiter(params);
  std::int64_t t = 0;
  // Walking up to the curb: the danger is told, loud.
  auto events = hold(arbiter, D, GaitState::kUnsteady, 0.9, 1.0, &t, 0.3);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].cue, Cue::kDanger);
  EXPECT_FALSE(events[0].quiet);
  // Standing at it: quiet after 2 s, the cue still danger.
  events = hold(arbiter, D, GaitState::kStill, 0.6, 3.0, &t);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].cue, Cue::kDanger);
  EXPECT_EQ(events[0].previous, Cue::kDanger);
  EXPECT_TRUE(events[0].quiet);
  EXPECT_TRUE(arbiter.quiet());
  // Moving on toward the edge: loud again at once, though the gait model still says still
  // (a rollator rolls without pitching).
  events = hold(arbiter, D, GaitState::kStill, 0.6, 0.5, &t, 0.5);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_FALSE(events[0].quiet);
  EXPECT_EQ(events[0].cue, Cue::kDanger);
  EXPECT_LT(static_cast<double>(events[0].t_ns - (t - static_cast<std::int64_t>(0.5e9))) / 1e9,
            0.3);
}

TEST(Arbiter, WalkingOrFaultsAreNeverQuiet) {
  ArbiterParams params;
  params.still_after_s = 1.0;
  {
    Arbiter arbiter(params);
    std::int64_t t = 0;
    for (const auto& e : hold(arbiter, D, GaitState::kWalking, 0.6, 5.0, &t)) {
      EXPECT_FALSE(e.quiet);
    }
    EXPECT_FALSE(arbiter.quiet());
  }
  {
    Arbiter arbiter(params);
    std::int64_t t = 0;
    const auto events = hold(arbiter, U, GaitState::kStill, -1.0, 5.0, &t);
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(arbiter.cue(), Cue::kFault);
    EXPECT_FALSE(arbiter.quiet());
  }
  {
    params.still_after_s = 0.0;  // the mode off
    Arbiter arbiter(params);
    std::int64_t t = 0;
    hold(arbiter, W, GaitState::kStill, 1.4, 10.0, &t);
    EXPECT_FALSE(arbiter.quiet());
  }
}

TEST(Arbiter, ANewCueIsToldInFullEvenToAUserStandingStill) {
  ArbiterParams params;
  params.still_after_s = 1.0;
  Arbiter arbiter(params);
  std::int64_t t = 0;
  hold(arbiter, W, GaitState::kStill, 1.3, 3.0, &t);
  ASSERT_TRUE(arbiter.quiet());
  // A danger appears (something moved the edge nearer): raised loud, quiet only after
  // still_after_s more.
  const auto events = hold(arbiter, D, GaitState::kStill, 0.8, 0.8, &t);
  const auto danger = std::find_if(events.begin(), events.end(),
                                   [](const CueEvent& e) { return e.cue == Cue::kDanger; });
  ASSERT_NE(danger, events.end());
  EXPECT_FALSE(danger->quiet);
  EXPECT_FALSE(arbiter.quiet());
}

}  // namespace
}  // namespace stepguard::arbiter_test
