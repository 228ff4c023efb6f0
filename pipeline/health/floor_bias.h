#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/ground_geometry.h"

namespace stepguard {

// The floor's disparity against the floor plane, column by column: the median residual in
// each fifth of the view's width. A flat floor fits a disparity plane exactly (eq. 2 of
// robotic-sensing-partially-sighted), so a residual that stays on one side of it, frame
// after frame, is the rig's: residual distortion or mismatched intrinsics, which bend the
// floor's disparity towards the image's sides (issue 23's real 30 mm rig: -0.5 to -1.1 px
// in the left fifth, +0.4 to +2 px in the right fifth).
struct FloorBiasColumns {
  static constexpr int kColumns = 5;
  std::array<double, kColumns> median_px{};  // per fifth, left to right
  std::array<int, kColumns> pixels{};        // residuals within the gate that it was taken from
};

// Measures FloorBiasColumns on the lower half of the view (the nearest floor, where a
// drop-off is decided), every second pixel of every second row. Residuals beyond gate_px
// are not floor (a step, an obstacle) and are left out. Buffers are sized at construction:
// measure() allocates nothing.
class FloorBiasMeter {
 public:
  explicit FloorBiasMeter(double gate_px = 3.0);

  // disparity16: CV_16S in 1/16 px; pixels below min_d16 carry no depth.
  const FloorBiasColumns& measure(const cv::Mat& disparity16, const cv::Rect& roi, int min_d16,
                                  const DisparityPlane& floor);

 private:
  int gate16_;
  std::vector<std::uint32_t> counts_;  // kColumns histograms of residuals, 1/16 px bins
  FloorBiasColumns result_;
};

}  // namespace stepguard
