#pragma once

#include <opencv2/core.hpp>

#include "tools/scenegen/render.h"

namespace stepguard::scenegen {

// Ground truth of the directly accessible section for a left-camera view
// (accessible-section-detection.txt, section 5.1.2: a valid section connects to the
// bottom image border): pixels that see a tread at the level of the floor under the
// camera (within tolerance_m), joined to the bottom row through such pixels. 255 in the
// section, 0 elsewhere (CV_8U at the rig's size).
cv::Mat accessible_truth(const Renderer& renderer, const CameraPose& pose,
                         double tolerance_m = 0.01);

}  // namespace stepguard::scenegen
