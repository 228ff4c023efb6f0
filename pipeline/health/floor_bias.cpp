#include "pipeline/health/floor_bias.h"

#include <algorithm>
#include <cmath>

namespace stepguard {

FloorBiasMeter::FloorBiasMeter(double gate_px)
    : gate16_(std::max(1, static_cast<int>(std::lround(gate_px * 16.0)))),
      counts_(static_cast<std::size_t>(FloorBiasColumns::kColumns * (2 * gate16_ + 1))) {}

const FloorBiasColumns& FloorBiasMeter::measure(const cv::Mat& disparity16, const cv::Rect& roi,
                                                int min_d16, const DisparityPlane& floor) {
  std::fill(counts_.begin(), counts_.end(), 0U);
  result_ = FloorBiasColumns{};
  const cv::Rect area = roi & cv::Rect(cv::Point(0, 0), disparity16.size());
  if (disparity16.type() != CV_16S || area.width < FloorBiasColumns::kColumns || area.height < 2) {
    return result_;
  }
  const int bins = 2 * gate16_ + 1;
  for (int v = area.y + area.height / 2; v < area.y + area.height; v += 2) {
    const auto* row = disparity16.ptr<std::int16_t>(v);
    for (int u = area.x; u < area.x + area.width; u += 2) {
      if (row[u] < min_d16) {
        continue;
      }
      const double plane16 = floor.at(u, v) * 16.0;
      const int residual = row[u] - static_cast<int>(std::lround(plane16));
      if (residual < -gate16_ || residual > gate16_) {
        continue;
      }
      const int column = (u - area.x) * FloorBiasColumns::kColumns / area.width;
      ++counts_[static_cast<std::size_t>(column * bins + residual + gate16_)];
      ++result_.pixels[static_cast<std::size_t>(column)];
    }
  }
  for (int c = 0; c < FloorBiasColumns::kColumns; ++c) {
    const int n = result_.pixels[static_cast<std::size_t>(c)];
    if (n == 0) {
      continue;
    }
    int seen = 0;
    for (int b = 0; b < bins; ++b) {
      seen += static_cast<int>(counts_[static_cast<std::size_t>(c * bins + b)]);
      if (2 * seen >= n) {
        result_.median_px[static_cast<std::size_t>(c)] = (b - gate16_) / 16.0;
        break;
      }
    }
  }
  return result_;
}

}  // namespace stepguard
