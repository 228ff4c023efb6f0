#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include "alerts/haptic_pattern.h"
#include "alerts/haptic_player.h"
#include "drivers/gpiod_motor_lines.h"
#include "pipeline/runtime/clock.h"
#include "recorded_lines.h"
#include "tests/support/eventually.h"

namespace stepguard::haptics_test {
namespace {

using testing::RecordedLines;

constexpr std::int64_t kMs = 1'000'000;
const PulseRange kBands{1.00, 1.69};

HapticCommand command(Cue cue, Side side = Side::kNone, double distance_m = -1.0) {
  return {cue, side, distance_m, 0};
}

TEST(HapticPattern, DangerIsContinuousOnItsSide) {
  const HapticParams p;
  const std::uint8_t all = kLeftMotor | kCentreMotor | kRightMotor;
  for (const std::int64_t t : {std::int64_t{0}, 123 * kMs, 5000 * kMs}) {
    EXPECT_EQ(motor_state(p, kBands, all, command(Cue::kDanger, Side::kLeft), t).on, kLeftMotor);
  }
  EXPECT_EQ(motor_state(p, kBands, all, command(Cue::kDanger, Side::kCentre), 0).on, kCentreMotor);
  // Without a centre motor, centre is both sides; a missing side falls back to what is fitted.
  EXPECT_EQ(motors_for(Side::kCentre, kLeftMotor | kRightMotor), kLeftMotor | kRightMotor);
  EXPECT_EQ(motors_for(Side::kRight, kCentreMotor), kCentreMotor);
  EXPECT_EQ(motor_state(p, kBands, all, command(Cue::kNone), 0).on, 0);
}

TEST(HapticPattern, WarningPulsesFasterAsTheEdgeNears) {
  HapticParams p;
  EXPECT_DOUBLE_EQ(warning_period_s(p, kBands, 1.69), p.far_period_s);
  EXPECT_DOUBLE_EQ(warning_period_s(p, kBands, -1.0), p.far_period_s);
  EXPECT_DOUBLE_EQ(warning_period_s(p, kBands, 1.00), p.near_period_s);
  EXPECT_LT(warning_period_s(p, kBands, 1.2), warning_period_s(p, kBands, 1.5));
  // At 1.69 m: on for 100 ms every 800 ms.
  const HapticCommand far = command(Cue::kWarning, Side::kNone, 1.69);
  MotorState s = motor_state(p, kBands, kCentreMotor, far, 0);
  EXPECT_EQ(s.on, kCentreMotor);
  EXPECT_EQ(s.next_change_ns, 100 * kMs);
  s = motor_state(p, kBands, kCentreMotor, far, 100 * kMs);
  EXPECT_EQ(s.on, 0);
  EXPECT_EQ(s.next_change_ns, 800 * kMs);
  EXPECT_EQ(motor_state(p, kBands, kCentreMotor, far, 850 * kMs).on, kCentreMotor);
  // At 1.0 m: every 250 ms.
  const HapticCommand near = command(Cue::kWarning, Side::kNone, 1.0);
  EXPECT_EQ(motor_state(p, kBands, kCentreMotor, near, 260 * kMs).on, kCentreMotor);
  EXPECT_EQ(motor_state(p, kBands, kCentreMotor, near, 360 * kMs).on, 0);
}

TEST(HapticPattern, AnObstacleIsADoubleTapOnItsSideComingFasterAsItNears) {
  HapticParams p;
  const PulseRange range{1.00, 1.69, 0.5, 2.0};
  EXPECT_DOUBLE_EQ(obstacle_period_s(p, range, 2.0), p.far_period_s);
  EXPECT_DOUBLE_EQ(obstacle_period_s(p, range, 0.5), p.near_period_s);
  EXPECT_LT(obstacle_period_s(p, range, 1.0), obstacle_period_s(p, range, 1.5));
  const std::uint8_t all = kLeftMotor | kCentreMotor | kRightMotor;
  const HapticCommand far = command(Cue::kObstacle, Side::kRight, 2.0);
  // Taps of 50 ms (half a warning pulse): on, off, on, then off to the end of 800 ms.
  const std::int64_t expected_on[] = {0, 10, 49, 100, 120};
  for (const std::int64_t ms : expected_on) {
    EXPECT_EQ(motor_state(p, range, all, far, ms * kMs).on, kRightMotor) << ms;
  }
  for (const std::int64_t ms : {50, 99, 150, 400, 799}) {
    EXPECT_EQ(motor_state(p, range, all, far, ms * kMs).on, 0) << ms;
  }
  EXPECT_EQ(motor_state(p, range, all, far, 0).next_change_ns, 50 * kMs);
  EXPECT_EQ(motor_state(p, range, all, far, 60 * kMs).next_change_ns, 100 * kMs);
  EXPECT_EQ(motor_state(p, range, all, far, 160 * kMs).next_change_ns, 800 * kMs);
  EXPECT_EQ(motor_state(p, range, all, far, 810 * kMs).on, kRightMotor);
  // Near, the period is 250 ms: the next double tap starts at 250 ms.
  const HapticCommand near = command(Cue::kObstacle, Side::kLeft, 0.4);
  EXPECT_EQ(motor_state(p, range, all, near, 260 * kMs).on, kLeftMotor);
  EXPECT_EQ(motor_state(p, range, all, near, 310 * kMs).on, 0);
}

TEST(HapticPattern, FaultHasARhythmOfItsOwnOnEveryMotor) {
  const HapticParams p;
  const std::uint8_t fitted = kLeftMotor | kRightMotor;
  const HapticCommand fault = command(Cue::kFault, Side::kLeft, 0.5);
  std::vector<std::uint8_t> per_10ms;
  for (std::int64_t t = 0; t < 1180 * kMs; t += 10 * kMs) {
    per_10ms.push_back(motor_state(p, kBands, fitted, fault, t).on);
  }
  // Three buzzes of 80 ms with 80 ms gaps, then 700 ms still, on both motors.
  int edges = 0;
  for (std::size_t i = 1; i < per_10ms.size(); ++i) {
    edges += per_10ms[i] != per_10ms[i - 1];
  }
  EXPECT_EQ(edges, 5);
  EXPECT_EQ(per_10ms[0], fitted);
  EXPECT_EQ(per_10ms[9], 0);
  EXPECT_EQ(per_10ms[17], fitted);
  EXPECT_EQ(per_10ms[40], 0);
  EXPECT_EQ(per_10ms[117], 0);
  EXPECT_EQ(motor_state(p, kBands, fitted, fault, 1180 * kMs).on, fitted) << "and again";
}

TEST(HapticPattern, NoticesAreLongBuzzesOnEveryMotorSetApartFromTheCues) {
  const std::uint8_t fitted = kLeftMotor | kCentreMotor | kRightMotor;
  struct At {
    std::int64_t t_ms;
    std::uint8_t on;
    std::int64_t next_ms;  // -1: never
  };
  auto expect_rhythm = [&](Notice notice, const std::vector<At>& script) {
    const std::int64_t start = 5000 * kMs;
    for (const At& at : script) {
      const MotorState state = notice_state(notice, fitted, start, start + at.t_ms * kMs);
      EXPECT_EQ(state.on, at.on) << to_string(notice) << " at " << at.t_ms << " ms";
      EXPECT_EQ(state.next_change_ns, at.next_ms < 0 ? std::numeric_limits<std::int64_t>::max()
                                                     : start + at.next_ms * kMs)
          << to_string(notice) << " at " << at.t_ms << " ms";
    }
  };
  // Off 300 ms, a 400 ms buzz, 200 ms off, then a short buzz (the IMU) or a long one (the
  // audio), then 500 ms off: no cue has a buzz longer than a warning's 100 ms pulse but the
  // danger, which is continuous on its side only.
  expect_rhythm(Notice::kImuLost, {{0, 0, 300},
                                   {299, 0, 300},
                                   {300, fitted, 700},
                                   {650, fitted, 700},
                                   {700, 0, 900},
                                   {900, fitted, 980},
                                   {980, 0, 1480},
                                   {1480, 0, -1},
                                   {9000, 0, -1}});
  expect_rhythm(Notice::kAudioLost, {{100, 0, 300},
                                     {300, fitted, 700},
                                     {800, 0, 900},
                                     {1200, fitted, 1300},
                                     {1300, 0, 1800},
                                     {1800, 0, -1}});
  EXPECT_EQ(notice_length_ns(Notice::kImuLost), 1480 * kMs);
  EXPECT_EQ(notice_length_ns(Notice::kAudioLost), 1800 * kMs);
  EXPECT_EQ(notice_length_ns(Notice::kNone), 0);
  EXPECT_EQ(notice_state(Notice::kNone, fitted, 0, 0).on, 0);
}

// The player runs on its own thread, without SCHED_FIFO unless privileged: on a loaded
// machine it wakes late. An edge is never early (the pattern runs from the cue's change),
// and the checks below allow it this late, enough for a machine ten times slower.
constexpr double kLateMs = 300.0;
// "At once": a change reaches the motors within this. The delay itself is a figure the
// service logs (CUE_TO_EDGE_*), not a timed assertion.
constexpr std::int64_t kAtOnceNs = 1000 * kMs;
constexpr std::int64_t kForever = std::numeric_limits<std::int64_t>::max();

using testing::eventually;

std::size_t edge_count(RecordedLines& lines) {
  std::lock_guard lock(lines.mutex);
  return lines.edges.size();
}

TEST(HapticPlayer, PlaysThePatternsAndStopsTheMotorsOnExit) {
  HapticParams params;
  RecordedLines lines;
  std::vector<std::string> errors;
  HapticPlayer player(params, kBands, lines, [&](std::string_view m) { errors.emplace_back(m); });
  player.start();
  CueEvent warning;
  warning.cue = Cue::kWarning;
  warning.distance_m = 1.69;
  warning.side = Side::kRight;
  const std::int64_t t0 = monotonic_ns();
  player.on_cue(warning, t0);
  // Pulses at 0, 0.8 and 1.6 s: the danger comes in the gap after the second, once its end
  // is seen (0.7 s before the third).
  ASSERT_TRUE(eventually([&] { return edge_count(lines) >= 4; }));
  CueEvent danger = warning;
  danger.cue = Cue::kDanger;
  const std::int64_t t1 = monotonic_ns();
  player.on_cue(danger, t1);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  player.stop();

  std::lock_guard lock(lines.mutex);
  ASSERT_GE(lines.edges.size(), 6u);
  // The warning: right motor pulses of 100 ms, starting at once, one every 0.8 s.
  EXPECT_EQ(lines.edges[0].second, kRightMotor);
  EXPECT_LT(lines.edges[0].first - t0, kAtOnceNs);
  const double expected_ms[] = {0.0, 100.0, 800.0, 900.0};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(lines.edges[i].second, i % 2 == 0 ? kRightMotor : 0) << "edge " << i;
    const double at_ms = static_cast<double>(lines.edges[i].first - t0) / kMs;
    EXPECT_GE(at_ms, expected_ms[i]) << "edge " << i << " early";
    EXPECT_LE(at_ms, expected_ms[i] + kLateMs) << "edge " << i;
  }
  int pulses = 0;
  std::int64_t danger_edge_ns = -1;
  for (const auto& [t, on] : lines.edges) {
    if (t < t1 && on == kRightMotor) {
      ++pulses;
    }
    if (t >= t1 && on == kRightMotor && danger_edge_ns < 0) {
      danger_edge_ns = t;
    }
  }
  EXPECT_EQ(pulses, 2);
  ASSERT_GE(danger_edge_ns, 0);
  EXPECT_LT(danger_edge_ns - t1, kAtOnceNs) << "the danger is felt at once";
  EXPECT_EQ(lines.edges.back().second, 0) << "motors stop when the player stops";
  EXPECT_EQ(player.latency().count, 2u);
  EXPECT_TRUE(errors.empty());
}

TEST(HapticPlayer, ADangerHeldQuietlyStopsTheMotorUntilTheUserMoves) {
  HapticParams params;
  RecordedLines lines;
  HapticPlayer player(params, kBands, lines, [](std::string_view) {});
  player.start();
  CueEvent danger;
  danger.cue = Cue::kDanger;
  danger.distance_m = 0.6;
  danger.side = Side::kRight;
  // Each change once the last one is felt: a later one must not replace it unseen.
  player.on_cue(danger, monotonic_ns());
  ASSERT_TRUE(eventually([&] { return edge_count(lines) >= 1; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  CueEvent quiet = danger;
  quiet.previous = Cue::kDanger;
  quiet.quiet = true;
  const std::int64_t t_quiet = monotonic_ns();
  player.on_cue(quiet, t_quiet);
  ASSERT_TRUE(eventually([&] { return edge_count(lines) >= 2; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  CueEvent moving = quiet;
  moving.quiet = false;
  const std::int64_t t_moving = monotonic_ns();
  player.on_cue(moving, t_moving);
  ASSERT_TRUE(eventually([&] { return edge_count(lines) >= 3; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  player.stop();

  std::lock_guard lock(lines.mutex);
  // On (the danger), off once quiet, on again when moving, off at the end.
  std::vector<std::uint8_t> states;
  for (const auto& [t, on] : lines.edges) {
    states.push_back(on);
  }
  ASSERT_EQ(states.size(), 4u);
  EXPECT_EQ(states[0], kRightMotor);
  EXPECT_EQ(states[1], 0);
  EXPECT_GE(lines.edges[1].first, t_quiet);
  EXPECT_EQ(states[2], kRightMotor);
  EXPECT_GE(lines.edges[2].first, t_moving);
  EXPECT_EQ(states[3], 0);
  EXPECT_EQ(player.latency().count, 1u) << "only the danger's raise is a cue change";
}

// The edges recorded in [from, to), as (ms since `from`, motors on).
std::vector<std::pair<double, std::uint8_t>> edges_from(RecordedLines& lines, std::int64_t from,
                                                        std::int64_t to) {
  std::lock_guard lock(lines.mutex);
  std::vector<std::pair<double, std::uint8_t>> out;
  for (const auto& [t, on] : lines.edges) {
    if (t >= from && t < to) {
      out.emplace_back(static_cast<double>(t - from) / kMs, on);
    }
  }
  return out;
}

// The edges of a notice's rhythm that could begin at 0 ms (the moment it was asked for, or
// the cue before it ended): on at 300 ms (its lead), off 400 ms on, on again 200 ms later,
// off after the last buzz. Each edge never early and at most kLateMs late.
void expect_notice_edges(const std::vector<std::pair<double, std::uint8_t>>& edges,
                         double last_buzz_ms, std::uint8_t fitted, const char* what) {
  ASSERT_EQ(edges.size(), 4u) << what;
  const double expected_ms[] = {300.0, 700.0, 900.0, 900.0 + last_buzz_ms};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(edges[i].second, i % 2 == 0 ? fitted : 0) << what << ", edge " << i;
    EXPECT_GE(edges[i].first, expected_ms[i]) << what << ", edge " << i << " early";
    EXPECT_LE(edges[i].first, expected_ms[i] + kLateMs) << what << ", edge " << i;
  }
}

TEST(HapticPlayer, ANoticeWaitsForADangerAndOneCutOffIsFeltAgainInFull) {
  HapticParams params;
  RecordedLines lines;
  const std::uint8_t all = lines.fitted();
  HapticPlayer player(params, kBands, lines, [](std::string_view) {});
  player.start();
  // Each step waits for what the one before should bring, however slow the machine.
  // Nothing ahead: the audio's notice is felt at once (after its 300 ms lead).
  const std::int64_t t0 = monotonic_ns();
  player.on_notice(Notice::kAudioLost, t0);
  ASSERT_TRUE(eventually([&] { return player.notices_felt() >= 1; }));
  // A danger on the right, and the IMU lost during it: the danger alone is felt until it
  // is over, then the notice.
  const std::int64_t t1 = monotonic_ns();
  CueEvent danger;
  danger.cue = Cue::kDanger;
  danger.distance_m = 0.6;
  danger.side = Side::kRight;
  player.on_cue(danger, t1);
  ASSERT_TRUE(eventually([&] { return !edges_from(lines, t1, kForever).empty(); }));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  player.on_notice(Notice::kImuLost, monotonic_ns());
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::int64_t t2 = monotonic_ns();
  CueEvent none;
  none.previous = Cue::kDanger;
  player.on_cue(none, t2);
  ASSERT_TRUE(eventually([&] { return player.notices_felt() >= 2; }));
  // A notice cut off by a danger in its first buzz is felt again in full once it is over.
  const std::int64_t t3 = monotonic_ns();
  player.on_notice(Notice::kImuLost, t3);
  ASSERT_TRUE(eventually([&] { return !edges_from(lines, t3, kForever).empty(); }));
  const std::int64_t t4 = monotonic_ns();  // in the 400 ms buzz just begun
  player.on_cue(danger, t4);
  ASSERT_TRUE(eventually([&] { return !edges_from(lines, t4, kForever).empty(); }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const std::int64_t t5 = monotonic_ns();
  player.on_cue(none, t5);
  ASSERT_TRUE(eventually([&] { return player.notices_felt() >= 3; }));
  player.stop();
  const std::int64_t t6 = monotonic_ns();

  const auto audio = edges_from(lines, t0, t1);
  expect_notice_edges(audio, 400.0, all, "the audio's notice");

  const auto during = edges_from(lines, t1, t2);
  ASSERT_EQ(during.size(), 1u) << "the danger alone, continuous";
  EXPECT_EQ(during[0].second, kRightMotor);

  const auto after = edges_from(lines, t2, t3);
  ASSERT_EQ(after.size(), 5u);
  EXPECT_EQ(after[0].second, 0) << "the danger over";
  EXPECT_LT(after[0].first, static_cast<double>(kAtOnceNs) / kMs);
  const std::vector<std::pair<double, std::uint8_t>> imu(after.begin() + 1, after.end());
  expect_notice_edges(imu, 80.0, all, "the IMU's notice after the danger");

  // Cut at t4 (in its first buzz): the danger takes the right motor at once; then, from
  // t5, the notice again, whole.
  const auto cut = edges_from(lines, t3, t5);
  ASSERT_EQ(cut.size(), 2u);
  EXPECT_EQ(cut[0].second, all);
  EXPECT_GE(cut[0].first, 300.0) << "after its lead";
  EXPECT_EQ(cut[1].second, kRightMotor);
  const double t4_ms = static_cast<double>(t4 - t3) / kMs;
  EXPECT_GE(cut[1].first, t4_ms);
  EXPECT_LT(cut[1].first - t4_ms, static_cast<double>(kAtOnceNs) / kMs);
  const auto again = edges_from(lines, t5, t6);
  ASSERT_EQ(again.size(), 6u) << "off, the notice's four edges, and off at the end";
  EXPECT_EQ(again[0].second, 0);
  const std::vector<std::pair<double, std::uint8_t>> whole(again.begin() + 1, again.end() - 1);
  expect_notice_edges(whole, 80.0, all, "the IMU's notice again, whole");
  EXPECT_EQ(player.notices_felt(), 3u);
}

TEST(HapticPlayer, TwoNoticesAreBothFeltAndADangerHeldQuietlyStillHoldsThemBack) {
  HapticParams params;
  RecordedLines lines;
  HapticPlayer player(params, kBands, lines, [](std::string_view) {});
  player.start();
  CueEvent danger;
  danger.cue = Cue::kDanger;
  danger.distance_m = 0.6;
  player.on_cue(danger, monotonic_ns());
  CueEvent quiet = danger;
  quiet.previous = Cue::kDanger;
  quiet.quiet = true;  // the user stands still before the edge: the motor stops
  player.on_cue(quiet, monotonic_ns());
  player.on_notice(Notice::kImuLost, monotonic_ns());
  player.on_notice(Notice::kAudioLost, monotonic_ns());
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  EXPECT_EQ(player.notices_felt(), 0u) << "the edge is still ahead";
  {
    std::lock_guard lock(lines.mutex);
    EXPECT_TRUE(lines.edges.empty() || lines.edges.back().second == 0) << "quiet: nothing runs";
  }
  CueEvent none;
  none.previous = Cue::kDanger;
  player.on_cue(none, monotonic_ns());
  // Both, one after the other (1.48 s and 1.8 s), with no cue to wake the player between.
  EXPECT_TRUE(eventually([&] { return player.notices_felt() >= 2; }));
  player.stop();
  EXPECT_EQ(player.notices_felt(), 2u);
}

TEST(GpiodMotorLines, AMissingChipIsAnErrorNamingIt) {
  HapticParams params;
  params.chip = "stepguard-no-such-chip";
  params.left_line = 3;
  try {
    GpiodMotorLines lines(params);
    FAIL() << "opened a chip that does not exist";
  } catch (const GpioError& e) {
    EXPECT_NE(std::string(e.what()).find("GPIO chip stepguard-no-such-chip: cannot open"),
              std::string::npos)
        << e.what();
  }
  params.left_line = -1;
  EXPECT_THROW(GpiodMotorLines{params}, GpioError);  // no motor configured
}

}  // namespace
}  // namespace stepguard::haptics_test
