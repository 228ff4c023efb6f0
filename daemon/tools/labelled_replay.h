#pragma once

#include <functional>
#include <string>

#include "config/config.h"
#include "pipeline/hazards/hazard_report.h"
#include "pipeline/runtime/disparity_frame.h"
#include "pipeline/runtime/stereo_frame.h"
#include "pipeline/runtime/stereo_stages.h"

namespace stepguard {

// One frame of a labelled recording after the pipeline's stages have run on it.
struct LabelledFrame {
  const StereoFrame& frame;
  const DisparityFrame& disparity;
  const HazardReport& report;
  const StereoStages& stages;
  bool labelled;       // the recording's labels.csv has this frame
  DropOffState label;  // valid when labelled
};

// A recording's scene name: its folder's (a trailing slash ignored).
std::string scene_name(const std::string& dir);

// Runs the per-frame stages (no threads: every frame, in order) over a labelled recording
// (labels.csv beside mav0/) and calls back for each frame; returns the scene's name (the
// recording folder's). Unlabelled frames are reported to stderr once, with their count.
// `calibration`, when given, replaces the config's (a calibration made wrong on purpose).
std::string replay_labelled(const Config& config, const std::string& dir,
                            const std::function<void(const LabelledFrame&)>& on_frame,
                            const StereoCalibration* calibration = nullptr);

}  // namespace stepguard
