#include "pipeline/evaluation/disparity_metrics.h"

#include <cmath>

namespace stepguard {

namespace {

double share(std::uint64_t part, std::uint64_t whole) {
  return static_cast<double>(part) / static_cast<double>(whole);
}

}  // namespace

DisparityScore score_disparity(const cv::Mat& disparity16, int min_valid16,
                               const cv::Mat& ground_truth_px, const cv::Mat& mask) {
  CV_Assert(disparity16.type() == CV_16SC1 && ground_truth_px.type() == CV_32FC1 &&
            disparity16.size() == ground_truth_px.size());
  CV_Assert(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == disparity16.size()));
  DisparityScore s;
  std::uint64_t bad1 = 0, bad2 = 0;
  double error_sum = 0.0;
  for (int y = 0; y < disparity16.rows; ++y) {
    const short* d = disparity16.ptr<short>(y);
    const float* g = ground_truth_px.ptr<float>(y);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
    for (int x = 0; x < disparity16.cols; ++x) {
      if (!(g[x] > 0.0F) || (m != nullptr && m[x] == 0)) {
        continue;
      }
      ++s.ground_truth_pixels;
      if (d[x] < min_valid16) {
        continue;
      }
      ++s.estimated_pixels;
      const double error = std::abs(d[x] / 16.0 - static_cast<double>(g[x]));
      error_sum += error;
      bad1 += error > 1.0;
      bad2 += error > 2.0;
    }
  }
  if (s.ground_truth_pixels > 0) {
    s.density = share(s.estimated_pixels, s.ground_truth_pixels);
    s.bad2_all = share(bad2 + s.ground_truth_pixels - s.estimated_pixels, s.ground_truth_pixels);
  }
  if (s.estimated_pixels > 0) {
    s.bad1 = share(bad1, s.estimated_pixels);
    s.bad2 = share(bad2, s.estimated_pixels);
    s.mean_abs_error_px = error_sum / static_cast<double>(s.estimated_pixels);
  }
  return s;
}

}  // namespace stepguard
