#pragma once

#include <cstdint>
#include <string>

#include "alerts/arbiter_params.h"
#include "alerts/audio_params.h"
#include "alerts/haptic_params.h"
#include "drivers/camera_params.h"
#include "drivers/depth_params.h"
#include "drivers/imu_params.h"
#include "drivers/recording_params.h"
#include "pipeline/geometry/mount.h"
#include "pipeline/ground/gait_params.h"
#include "pipeline/ground/ground_fit_params.h"
#include "pipeline/ground/ground_tracker_params.h"
#include "pipeline/hazards/accessible_section_params.h"
#include "pipeline/hazards/dropoff_params.h"
#include "pipeline/hazards/obstacle_params.h"
#include "pipeline/hazards/staircase_params.h"
#include "pipeline/health/calibration_check_params.h"
#include "pipeline/health/frozen_camera_params.h"
#include "pipeline/runtime/runtime_params.h"
#include "pipeline/stereo/matcher_params.h"
#include "pipeline/stereo/rectifier_params.h"

namespace stepguard {

// Severity of a log line; journald priorities follow syslog's.
enum class LogLevel : std::uint8_t { kDebug, kInfo, kWarning, kError };

// Where frames come from: a recording, live cameras through V4L2 or libcamera, or a depth
// camera (a TUM RGB-D sequence, or an OpenNI2 sensor).
enum class SourceType : std::uint8_t { kReplay, kV4l2, kLibcamera, kTumRgbd, kOpenni2 };

// Whether frames of this source carry depth rather than a right view.
inline bool is_depth_source(SourceType type) {
  return type == SourceType::kTumRgbd || type == SourceType::kOpenni2;
}

// Whether this source plays a recording (stereo or depth) rather than live cameras.
inline bool is_recording_source(SourceType type) {
  return type == SourceType::kReplay || type == SourceType::kTumRgbd;
}

// The frame source of `stepguard run`.
struct SourceParams {
  SourceType type = SourceType::kReplay;
  std::string path;               // recording folder (EuRoC layout, holding mav0/; TUM RGB-D
                                  // layout, holding depth.txt, for tum-rgbd)
  std::string calibration_file;   // stereo calibration YAML; empty = the recording's sensor.yaml
                                  // (live cameras need one)
  bool realtime = true;           // replay paced by the recorded timestamps
  bool loop = false;              // start the recording again at its end
  bool keep_every_frame = false;  // paced replay: late frames are taken, never dropped
};

// What the service keeps between runs.
struct StateParams {
  // The online calibration check's row correction; empty: $STATE_DIRECTORY/row-correction.yaml
  // when systemd gives the service a state directory (/var/lib/stepguard), else not kept.
  std::string row_correction_file;
};

// Logging.
struct LogParams {
  LogLevel level = LogLevel::kInfo;
};

// The whole configuration of the service: one YAML file, every key declared once in
// config/parameters.cpp.
struct Config {
  SourceParams source;
  RecordingParams recording;
  CameraParams camera;
  DepthParams depth;
  ImuParams imu;
  Mount mount;
  RectifierParams rectifier;
  MatcherParams matcher;
  DropOffParams dropoff;
  ObstacleParams obstacles;
  AccessibleSectionParams accessible;
  StaircaseParams staircase;
  GroundTrackerParams ground;
  GroundFitParams ground_fit;
  GaitParams gait;
  FrozenCameraParams frozen;
  CalibrationCheckParams calibration_check;
  ArbiterParams arbiter;
  AudioParams audio;
  HapticParams haptics;
  RuntimeParams runtime;
  StateParams state;
  LogParams log;
};

}  // namespace stepguard
