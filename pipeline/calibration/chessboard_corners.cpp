#include "pipeline/calibration/chessboard_corners.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace stepguard {

namespace {

// The distance of the nearest two neighbouring corners along the board's rows or columns.
double nearest_corners_px(const std::vector<cv::Point2f>& corners, cv::Size board) {
  double nearest = std::numeric_limits<double>::infinity();
  for (int j = 0; j < board.height; ++j) {
    for (int i = 0; i < board.width; ++i) {
      const cv::Point2f& p = corners[static_cast<std::size_t>(j * board.width + i)];
      if (i + 1 < board.width) {
        nearest = std::min(
            nearest, cv::norm(p - corners[static_cast<std::size_t>(j * board.width + i + 1)]));
      }
      if (j + 1 < board.height) {
        nearest = std::min(
            nearest, cv::norm(p - corners[static_cast<std::size_t>((j + 1) * board.width + i)]));
      }
    }
  }
  return nearest;
}

}  // namespace

bool find_chessboard_corners(const cv::Mat& grey, const ChessboardDetectionParams& params,
                             std::vector<cv::Point2f>& corners) {
  CV_Assert(grey.type() == CV_8UC1);
  corners.clear();
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
  bool found = false;
  for (int scale = 1; scale <= std::max(1, params.max_scale) && !found; ++scale) {
    cv::Mat image = grey;
    if (scale > 1) {
      cv::resize(grey, image, cv::Size(), scale, scale, cv::INTER_LINEAR);
    }
    found = cv::findChessboardCorners(image, params.inner_corners, corners, flags);
    if (found && scale > 1) {
      const float to_original = 1.0F / static_cast<float>(scale);
      for (cv::Point2f& p : corners) {
        p *= to_original;
      }
    }
  }
  if (!found) {
    corners.clear();
    return false;
  }
  const double nearest = nearest_corners_px(corners, params.inner_corners);
  const int half = std::clamp(static_cast<int>(std::ceil(params.subpix_share * nearest)),
                              params.min_subpix_half, params.max_subpix_half);
  const cv::TermCriteria stop(cv::TermCriteria::COUNT + cv::TermCriteria::EPS,
                              params.subpix_iterations, params.subpix_epsilon);
  cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1), stop);
  return true;
}

}  // namespace stepguard
