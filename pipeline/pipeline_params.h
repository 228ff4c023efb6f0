#pragma once

#include "pipeline/accessible_section_params.h"
#include "pipeline/dropoff_params.h"
#include "pipeline/frame_queue.h"
#include "pipeline/gait_params.h"
#include "pipeline/ground_fit_params.h"
#include "pipeline/ground_tracker_params.h"
#include "pipeline/matcher_params.h"
#include "pipeline/mount.h"
#include "pipeline/obstacle_params.h"
#include "pipeline/rectifier_params.h"
#include "pipeline/runtime_params.h"
#include "pipeline/staircase_params.h"
#include "pipeline/stereo_calibration.h"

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
  RuntimeParams runtime;
  DropPolicy drop_policy = DropPolicy::kNewestWins;
};

}  // namespace stepguard
