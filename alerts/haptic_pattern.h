#pragma once

#include <cstdint>

#include "alerts/cue.h"
#include "alerts/haptic_params.h"

namespace stepguard {

// The motors a pattern can drive, as bits of a mask.
enum MotorBit : std::uint8_t { kLeftMotor = 1, kCentreMotor = 2, kRightMotor = 4 };

// What the motors are told: a cue, where its hazard is, and since when.
struct HapticCommand {
  Cue cue = Cue::kNone;
  Side side = Side::kNone;
  double distance_m = -1.0;
  std::int64_t start_ns = 0;           // the pattern's phase starts here
  FaultKind fault = FaultKind::kNone;  // for kFault: why (kCalibration has its own rhythm)
};

// The motors at one instant, and when that next changes (INT64_MAX: never).
struct MotorState {
  std::uint8_t on = 0;
  std::int64_t next_change_ns = 0;
};

// The distances between which a pulse period runs from near to far: for a warning the
// drop-off classifier's bands, for an obstacle from obstacle_near_m to the arbiter's
// obstacle distance.
struct PulseRange {
  double near_m = 1.00;
  double far_m = 1.69;
  double obstacle_near_m = 0.50;
  double obstacle_far_m = 2.00;
};

// The fault's rhythm: three short buzzes, then a pause (1.18 s a cycle), on every motor.
inline constexpr std::int64_t kFaultBuzzNs = 80'000'000;
inline constexpr std::int64_t kFaultPauseNs = 700'000'000;
// "Calibration check needed" has a rhythm of its own, as its phrase is its own: a long buzz
// and two short ones, then the fault's pause (1.42 s a cycle), on every motor. A user who
// feels it knows the device is not broken but must be checked before it is trusted.
inline constexpr std::int64_t kCalibrationLongNs = 400'000'000;

// A notice's rhythm (alerts/cue.h), once on every motor, of buzzes longer than any cue's:
// the IMU lost is a long buzz and a short one, the audio lost two long ones. The motors are
// off kNoticeLeadNs before it and kNoticeGapNs after it, so that it is felt apart from the
// cues around it (a danger's continuous buzz running into it would feel longer, not new).
inline constexpr std::int64_t kNoticeLeadNs = 300'000'000;
inline constexpr std::int64_t kNoticeLongNs = 400'000'000;
inline constexpr std::int64_t kNoticeShortNs = 80'000'000;
inline constexpr std::int64_t kNoticePauseNs = 200'000'000;
inline constexpr std::int64_t kNoticeGapNs = 500'000'000;

// The length of a notice's rhythm, its lead and closing gap included (0 for kNone).
std::int64_t notice_length_ns(Notice notice);
// The motors at t_ns for a notice begun at start_ns (all off, next change INT64_MAX, once it
// is over).
MotorState notice_state(Notice notice, std::uint8_t fitted, std::int64_t start_ns,
                        std::int64_t t_ns);

// Which motors a hazard on `side` drives, of the `fitted` ones.
std::uint8_t motors_for(Side side, std::uint8_t fitted);

// The warning's pulse period at a distance: near_period_s at range.near_m, far_period_s at
// range.far_m and beyond (or an unknown distance), linear between.
double warning_period_s(const HapticParams& params, const PulseRange& range, double distance_m);
// The obstacle's, the same over range.obstacle_near_m .. obstacle_far_m. Its pulses are
// half a warning's long and come in pairs (a double tap), so an obstacle never feels like
// an edge. A staircase is felt the same way: for a rollator it is in the way; what kind,
// the audio says.
double obstacle_period_s(const HapticParams& params, const PulseRange& range, double distance_m);

// The pattern of a command at t_ns (pure: the player thread asks it for every edge).
MotorState motor_state(const HapticParams& params, const PulseRange& range, std::uint8_t fitted,
                       const HapticCommand& command, std::int64_t t_ns);

}  // namespace stepguard
