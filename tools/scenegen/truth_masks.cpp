#include "tools/scenegen/truth_masks.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace stepguard::scenegen {

cv::Mat accessible_truth(const Renderer& renderer, const CameraPose& pose, double tolerance_m) {
  const Rig& rig = renderer.scene().rig;
  const double floor_y = pose.position.y - rig.camera_height_m;
  constexpr std::uint8_t kLevel = 1, kReached = 255;
  cv::Mat mask(rig.height, rig.width, CV_8U, cv::Scalar(0));
  for (int v = 0; v < rig.height; ++v) {
    for (int u = 0; u < rig.width; ++u) {
      const Hit hit = renderer.cast_pixel(pose, u, v);
      if (hit.surface == Surface::kTread && std::abs(hit.point.y - floor_y) <= tolerance_m) {
        mask.at<std::uint8_t>(v, u) = kLevel;
      }
    }
  }
  // Joined to the bottom row, through 4-neighbours.
  for (int u = 0; u < rig.width; ++u) {
    if (mask.at<std::uint8_t>(rig.height - 1, u) == kLevel) {
      cv::floodFill(mask, cv::Point(u, rig.height - 1), kReached, nullptr, 0, 0, 4);
    }
  }
  cv::Mat truth;
  cv::compare(mask, kReached, truth, cv::CMP_EQ);
  return truth;
}

}  // namespace stepguard::scenegen
