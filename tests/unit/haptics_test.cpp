#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "alerts/haptic_pattern.h"
#include "alerts/haptic_player.h"
#include "drivers/gpiod_motor_lines.h"
#include "pipeline/clock.h"

namespace stepguard {
namespace {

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

// The boundary no GPIO chip reaches in this container: lines recorded with their times.
// (The libgpiod backend is built and run on the system-test VM's gpio-sim chip.)
class RecordedLines : public MotorLines {
 public:
  std::uint8_t fitted() const override { return kLeftMotor | kRightMotor; }
  void set(std::uint8_t on) override {
    std::lock_guard lock(mutex);
    edges.emplace_back(monotonic_ns(), on);
  }
  std::mutex mutex;
  std::vector<std::pair<std::int64_t, std::uint8_t>> edges;
};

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
  // Pulses at 0, 0.8 and 1.6 s: the danger comes in the gap after the second.
  std::this_thread::sleep_for(std::chrono::milliseconds(1350));
  CueEvent danger = warning;
  danger.cue = Cue::kDanger;
  const std::int64_t t1 = monotonic_ns();
  player.on_cue(danger, t1);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  player.stop();

  std::lock_guard lock(lines.mutex);
  ASSERT_GE(lines.edges.size(), 6u);
  // The warning: right motor pulses starting at once, one every 0.8 s (two in 1.35 s).
  EXPECT_EQ(lines.edges[0].second, kRightMotor);
  // "At once" against an 800 ms pattern; the delay itself is a figure the service logs
  // (CUE_TO_EDGE_*), not a timed assertion that would flake on a loaded machine.
  EXPECT_LT(lines.edges[0].first - t0, 100 * kMs);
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
  EXPECT_LT(danger_edge_ns - t1, 100 * kMs) << "the danger is felt at once";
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
  player.on_cue(danger, monotonic_ns());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  CueEvent quiet = danger;
  quiet.previous = Cue::kDanger;
  quiet.quiet = true;
  const std::int64_t t_quiet = monotonic_ns();
  player.on_cue(quiet, t_quiet);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  CueEvent moving = quiet;
  moving.quiet = false;
  const std::int64_t t_moving = monotonic_ns();
  player.on_cue(moving, t_moving);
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
}  // namespace stepguard
