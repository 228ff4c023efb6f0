#pragma once

#include "pipeline/geometry/mount.h"
#include "pipeline/geometry/stereo_calibration.h"
#include "pipeline/ground/gait_params.h"
#include "pipeline/ground/ground_fit_params.h"
#include "pipeline/ground/ground_tracker_params.h"
#include "pipeline/hazards/accessible_section_params.h"
#include "pipeline/hazards/dropoff_params.h"
#include "pipeline/hazards/obstacle_params.h"
#include "pipeline/hazards/staircase_params.h"
#include "pipeline/health/calibration_check_params.h"
#include "pipeline/health/frozen_camera_params.h"
#include "pipeline/runtime/frame_queue.h"
#include "pipeline/runtime/runtime_params.h"
#include "pipeline/stereo/matcher_params.h"
#include "pipeline/stereo/rectifier_params.h"

namespace stepguard {

// Everything the stages need to be built: the algorithms' parameters (StereoStages) and
// how the runtime joins them (StereoPipeline).
struct PipelineParams {
  StereoCalibration calibration;
  RectifierParams rectifier;
  MatcherParams matcher;
  Mount mount;
  DropOffParams dropoff;
  GroundTrackerParams ground;
  GroundFitParams ground_fit;
  GaitParams gait;
  ObstacleParams obstacles;
  AccessibleSectionParams accessible;
  StaircaseParams staircase;
  FrozenCameraParams frozen;
  CalibrationCheckParams calibration_check;
  RuntimeParams runtime;
  DropPolicy drop_policy = DropPolicy::kNewestWins;
};

}  // namespace stepguard
