#pragma once

#include <cstdint>
#include <string_view>

#include "pipeline/hazards/hazard_report.h"

namespace stepguard {

// What the user is being told, in rising urgency. kObstacle is something standing within
// the safety distance (arbiter.obstacle_distance_m); kStairs a staircase within
// arbiter.stairs_distance_m (up, down, or possible); kWarning and kDanger are drop-offs;
// kFault is a device that cannot see: it must never feel like a safe floor.
enum class Cue : std::uint8_t { kNone, kObstacle, kStairs, kWarning, kDanger, kFault };

// Why a fault was raised, which decides what the user is told: each has its own phrase, so
// the user knows whether to wait, move to light, or stop and get help.
//   kCannotSee: the window stayed blind (too few frames with readable depth);
//   kTooDark:   ... and its frames were dark (mean grey level below arbiter.dark_grey_level);
//   kCamera:    the source says its cameras are gone (unplugged, failing, silent);
//   kStalled:   no frame has reached the arbiter for fault_after_s (a stage stuck);
//   kFrozen:    the cameras keep delivering the same image (told as a camera fault);
//   kCalibration: the online calibration check found the rig out of line beyond what it
//               can correct or the drop-off margins tolerate ("calibration check needed").
enum class FaultKind : std::uint8_t {
  kNone,
  kCannotSee,
  kTooDark,
  kCamera,
  kStalled,
  kFrozen,
  kCalibration
};

std::string_view to_string(Cue cue);

// A device lost while the cameras still see: the IMU (the floor is then tracked by vision
// alone) or the audio (the motors alone tell the cues). It is not a cue: what lies ahead
// is told as before, and a notice never takes a cue's place: it is told only while nothing
// lies ahead (cue none), any cue cuts it off, and it is told again in full once clear.
// alerts/device_notices.h decides when it is due.
enum class Notice : std::uint8_t { kNone, kImuLost, kAudioLost };

std::string_view to_string(Notice notice);

// The nearest obstacle of a report within reach_m, as the cue tells it: its distance and
// the side of its sector's middle (the middle 12 degrees ahead); distance -1 when none.
struct NearestObstacle {
  double distance_m = -1.0;
  Side side = Side::kNone;
};
NearestObstacle nearest_obstacle(const ObstacleReport& obstacles, double reach_m);
std::string_view to_string(FaultKind kind);

// A change of cue, with the frame that caused it. A change of quiet alone keeps the cue
// (cue == previous): the user stood still before the hazard (quiet: told, not repeated), or
// moved again (the cue is repeated as before).
struct CueEvent {
  Cue cue = Cue::kNone;
  Cue previous = Cue::kNone;
  bool quiet = false;
  // Why, when cue is kFault (else kNone). A fault can change its kind without clearing
  // (a blind window whose cameras then go): cue == previous == kFault, kind changed.
  FaultKind fault = FaultKind::kNone;
  std::uint64_t frame_index = 0;
  std::int64_t t_ns = 0;        // sensor timestamp of the deciding frame
  std::int64_t latency_ns = 0;  // from that frame's capture to the decision
  double distance_m = -1.0;     // of the drop edge (the obstacle's, the first step's), when known
  Side side = Side::kNone;
  StairDirection stairs = StairDirection::kNone;  // for kStairs: which way
  int steps = 0;                                  // ... and how many steps were seen
  // The same cue told anew (a staircase that turns out to go the other way): not a change
  // of quiet.
  bool retold = false;
};

}  // namespace stepguard
