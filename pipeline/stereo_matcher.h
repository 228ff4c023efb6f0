#pragma once

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "pipeline/matcher_params.h"
#include "pipeline/rectified_geometry.h"

namespace stepguard {

// The disparity search a matcher runs at one working resolution, derived from
// MatcherParams and the rectified geometry.
struct DisparityRange {
  int min_disparity_px = 0;
  int num_disparities = 16;  // a multiple of 16, as StereoBM requires
  int block_size_px = 9;
};

// Derives the search from depth limits: d = fx * T / Z (eq. 1) for the nearest and
// farthest depth; an automatic SAD window scales the paper's 9 px at 320 px width.
DisparityRange disparity_range_for(const MatcherParams& params, const RectifiedGeometry& geometry);

// SAD block matching on a rectified pair: Konolige's matcher as OpenCV's StereoBM
// implements it (the seed paper's section 3.3). Output is CV_16S disparity in 1/16 px;
// pixels without a confident match hold (min_disparity - 1) * 16.
class StereoMatcher {
 public:
  StereoMatcher(const MatcherParams& params, const RectifiedGeometry& geometry);
  // With the search given directly (pairs without a calibration, such as Middlebury's);
  // the depth limits of params are then unused.
  StereoMatcher(const MatcherParams& params, const DisparityRange& range, cv::Size size);

  void compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity16);

  const DisparityRange& range() const { return range_; }

  // Columns where a match is possible at all: left of it the right camera does not see
  // what the left one does for any searched disparity.
  const cv::Rect& valid_roi() const { return valid_roi_; }

  // Whether a CV_16S disparity value is a match (not StereoBM's invalid marker).
  bool is_valid(short disparity16) const { return disparity16 >= range_.min_disparity_px * 16; }

 private:
  DisparityRange range_;
  cv::Rect valid_roi_;
  cv::Ptr<cv::StereoBM> bm_;
};

}  // namespace stepguard
