#include "pipeline/health/frame_change.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>

namespace stepguard {

FrameChange::FrameChange(int step_px) : step_(std::max(1, step_px)) {}

double FrameChange::update(const cv::Mat& grey) {
  if (grey.empty() || grey.type() != CV_8UC1) {
    have_previous_ = false;
    return -1.0;
  }
  const int rows = (grey.rows + step_ - 1) / step_;
  const int cols = (grey.cols + step_ - 1) / step_;
  const bool comparable = have_previous_ && previous_.rows == rows && previous_.cols == cols;
  if (previous_.rows != rows || previous_.cols != cols) {
    previous_.create(rows, cols, CV_8UC1);
  }
  std::uint64_t sum = 0;
  for (int r = 0; r < rows; ++r) {
    const std::uint8_t* in = grey.ptr<std::uint8_t>(r * step_);
    std::uint8_t* kept = previous_.ptr<std::uint8_t>(r);
    for (int c = 0; c < cols; ++c) {
      const std::uint8_t now = in[c * step_];
      sum += static_cast<std::uint64_t>(std::abs(static_cast<int>(now) - kept[c]));
      kept[c] = now;
    }
  }
  have_previous_ = true;
  if (!comparable) {
    return -1.0;
  }
  return static_cast<double>(sum) / (static_cast<double>(rows) * cols);
}

}  // namespace stepguard
