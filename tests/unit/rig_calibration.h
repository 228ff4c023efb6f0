#pragma once

#include "pipeline/geometry/stereo_calibration.h"
#include "tools/scenegen/scene.h"

namespace stepguard::testing {

// The rendered rig's own calibration: ideal pinholes, the right camera baseline_m to the
// right, so rectification is the identity.
inline StereoCalibration rig_calibration(const scenegen::Rig& rig) {
  StereoCalibration c;
  c.left.K = cv::Matx33d(rig.focal_px, 0.0, rig.cx(), 0.0, rig.focal_px, rig.cy(), 0.0, 0.0, 1.0);
  c.left.D.assign(5, 0.0);
  c.right = c.left;
  c.R = cv::Matx33d::eye();
  c.T = cv::Vec3d(-rig.baseline_m, 0.0, 0.0);
  c.image_size = cv::Size(rig.width, rig.height);
  return c;
}

}  // namespace stepguard::testing
