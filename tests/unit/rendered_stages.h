#pragma once

#include <cstdint>

#include "config/config.h"
#include "daemon/service.h"
#include "pipeline/runtime/stereo_stages.h"
#include "rig_calibration.h"
#include "tools/scenegen/render.h"

namespace stepguard::testing {

// The stages the service runs, over frames a scene renders through its own rig: each
// look() renders a pose (frame by frame, each with its own pixel noise, at 20 Hz),
// matches and perceives it.
class RenderedStages {
 public:
  RenderedStages(const scenegen::Scene& scene, const Config& config)
      : renderer_(scene), stages_(pipeline_params(config, rig_calibration(scene.rig))) {}

  const HazardReport& look(const scenegen::CameraPose& pose) {
    const scenegen::StereoPair pair = renderer_.render(pose, frames_);
    frame_.left = pair.left;
    frame_.right = pair.right;
    frame_.index = frames_;
    frame_.t_ns = frame_.t_mono_ns = static_cast<std::int64_t>(frames_) * 50'000'000;
    stages_.match(frame_, disparity_);
    stages_.perceive(disparity_, report_);
    ++frames_;
    return report_;
  }

  const scenegen::Renderer& renderer() const { return renderer_; }
  const StereoStages& stages() const { return stages_; }

 private:
  scenegen::Renderer renderer_;
  StereoStages stages_;
  StereoFrame frame_;
  DisparityFrame disparity_;
  HazardReport report_;
  std::uint64_t frames_ = 0;
};

}  // namespace stepguard::testing
