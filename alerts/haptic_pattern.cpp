#include "alerts/haptic_pattern.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace stepguard {

namespace {

constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

}  // namespace

std::uint8_t motors_for(Side side, std::uint8_t fitted) {
  std::uint8_t wanted = 0;
  switch (side) {
    case Side::kLeft:
      wanted = kLeftMotor;
      break;
    case Side::kRight:
      wanted = kRightMotor;
      break;
    case Side::kCentre:
      wanted = (fitted & kCentreMotor) != 0 ? kCentreMotor : (kLeftMotor | kRightMotor);
      break;
    case Side::kNone:
      wanted = fitted;
      break;
  }
  // A rig without that side's motor still feels the hazard, on whatever is fitted.
  return (wanted & fitted) != 0 ? static_cast<std::uint8_t>(wanted & fitted) : fitted;
}

namespace {

double period_between(const HapticParams& params, double near_m, double far_m, double distance_m) {
  if (!(distance_m >= 0.0) || distance_m >= far_m) {
    return params.far_period_s;
  }
  if (distance_m <= near_m) {
    return params.near_period_s;
  }
  const double share = (distance_m - near_m) / (far_m - near_m);
  return params.near_period_s + (params.far_period_s - params.near_period_s) * share;
}

}  // namespace

double warning_period_s(const HapticParams& params, const PulseRange& range, double distance_m) {
  return period_between(params, range.near_m, range.far_m, distance_m);
}

double obstacle_period_s(const HapticParams& params, const PulseRange& range, double distance_m) {
  return period_between(params, range.obstacle_near_m, range.obstacle_far_m, distance_m);
}

namespace {

// A notice's pauses and buzzes in turn, starting with the lead pause; the closing gap
// follows.
struct NoticeRhythm {
  std::array<std::int64_t, 4> segments_ns{};
};

NoticeRhythm rhythm_of(Notice notice) {
  switch (notice) {
    case Notice::kImuLost:
      return {{kNoticeLeadNs, kNoticeLongNs, kNoticePauseNs, kNoticeShortNs}};
    case Notice::kAudioLost:
      return {{kNoticeLeadNs, kNoticeLongNs, kNoticePauseNs, kNoticeLongNs}};
    case Notice::kNone:
      break;
  }
  return {};
}

}  // namespace

std::int64_t notice_length_ns(Notice notice) {
  if (notice == Notice::kNone) {
    return 0;
  }
  const NoticeRhythm rhythm = rhythm_of(notice);
  std::int64_t length = kNoticeGapNs;
  for (const std::int64_t segment : rhythm.segments_ns) {
    length += segment;
  }
  return length;
}

MotorState notice_state(Notice notice, std::uint8_t fitted, std::int64_t start_ns,
                        std::int64_t t_ns) {
  const std::int64_t since = std::max<std::int64_t>(0, t_ns - start_ns);
  const NoticeRhythm rhythm = rhythm_of(notice);
  std::int64_t segment_end = start_ns;
  for (std::size_t i = 0; i < rhythm.segments_ns.size(); ++i) {
    segment_end += rhythm.segments_ns[i];
    if (start_ns + since < segment_end) {
      return {i % 2 == 1 ? fitted : std::uint8_t{0}, segment_end};
    }
  }
  const std::int64_t end = start_ns + notice_length_ns(notice);
  return {0, t_ns < end ? end : kNever};
}

MotorState motor_state(const HapticParams& params, const PulseRange& range, std::uint8_t fitted,
                       const HapticCommand& command, std::int64_t t_ns) {
  const std::int64_t since = std::max<std::int64_t>(0, t_ns - command.start_ns);
  switch (command.cue) {
    case Cue::kNone:
      return {0, kNever};
    case Cue::kDanger:
      return {motors_for(command.side, fitted), kNever};
    case Cue::kObstacle:
    case Cue::kStairs: {
      // A double tap each period: tap, gap, tap, each half a warning pulse (at least 30 ms,
      // what a coin motor needs to spin up and be felt), the rest of the period off.
      const auto period = std::max<std::int64_t>(
          static_cast<std::int64_t>(1e9 * obstacle_period_s(params, range, command.distance_m)),
          4 * 30'000'000);
      const auto tap = std::clamp(static_cast<std::int64_t>(1e9 * params.pulse_s / 2),
                                  std::int64_t{30'000'000}, period / 4);
      const std::int64_t phase = since % period;
      const std::int64_t cycle_start = t_ns - phase;
      const std::int64_t slot = phase / tap;  // 0 and 2: on, 1: gap, 3 and on: off
      if (slot == 0 || slot == 2) {
        return {motors_for(command.side, fitted), cycle_start + (slot + 1) * tap};
      }
      return {0, slot == 1 ? cycle_start + 2 * tap : cycle_start + period};
    }
    case Cue::kWarning: {
      const auto period =
          static_cast<std::int64_t>(1e9 * warning_period_s(params, range, command.distance_m));
      const auto pulse = std::min(period / 2, static_cast<std::int64_t>(1e9 * params.pulse_s));
      const std::int64_t phase = since % period;
      const std::int64_t cycle_start = t_ns - phase;
      if (phase < pulse) {
        return {motors_for(command.side, fitted), cycle_start + pulse};
      }
      return {0, cycle_start + period};
    }
    case Cue::kFault: {
      if (command.fault == FaultKind::kCalibration) {
        // long, gap, short, gap, short, pause
        const std::array<std::int64_t, 6> segments{kCalibrationLongNs, kFaultBuzzNs, kFaultBuzzNs,
                                                   kFaultBuzzNs,       kFaultBuzzNs, kFaultPauseNs};
        std::int64_t cycle = 0;
        for (const std::int64_t s : segments) {
          cycle += s;
        }
        const std::int64_t phase = since % cycle;
        std::int64_t end = t_ns - phase;
        for (std::size_t i = 0; i < segments.size(); ++i) {
          end += segments[i];
          if (t_ns < end) {
            return {i % 2 == 0 && i < 5 ? fitted : std::uint8_t{0}, end};
          }
        }
        return {0, end};
      }
      const std::int64_t cycle = 6 * kFaultBuzzNs + kFaultPauseNs;
      const std::int64_t phase = since % cycle;
      const std::int64_t cycle_start = t_ns - phase;
      if (phase >= 6 * kFaultBuzzNs) {
        return {0, cycle_start + cycle};
      }
      const std::int64_t slot = phase / kFaultBuzzNs;  // even: buzz, odd: gap
      return {slot % 2 == 0 ? fitted : std::uint8_t{0}, cycle_start + (slot + 1) * kFaultBuzzNs};
    }
  }
  return {0, kNever};
}

}  // namespace stepguard
