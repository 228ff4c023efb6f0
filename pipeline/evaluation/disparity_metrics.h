#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace stepguard {

// Middlebury-style scores of a disparity map against ground truth (Scharstein & Szeliski,
// IJCV 2002): over the pixels with ground truth (and inside the mask, when one is given),
// the share with an estimate (density), and of those the share more than 1 and 2 px off
// (bad1, bad2) and the mean absolute error. bad2_all counts a missing estimate as bad too,
// so a sparse matcher cannot look good by saying nothing.
struct DisparityScore {
  std::uint64_t ground_truth_pixels = 0;
  std::uint64_t estimated_pixels = 0;
  double density = 0.0;
  double bad1 = 0.0;
  double bad2 = 0.0;
  double bad2_all = 0.0;
  double mean_abs_error_px = 0.0;
};

// disparity16: CV_16S in 1/16 px (StereoBM's output), values below min_valid16 mean no
// estimate; ground_truth_px: CV_32F in px, 0 (or less) = unknown; mask: empty or CV_8U.
DisparityScore score_disparity(const cv::Mat& disparity16, int min_valid16,
                               const cv::Mat& ground_truth_px, const cv::Mat& mask = cv::Mat());

}  // namespace stepguard
