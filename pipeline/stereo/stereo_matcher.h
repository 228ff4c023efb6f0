#pragma once

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <memory>

#include "pipeline/geometry/rectified_geometry.h"
#include "pipeline/stereo/block_matcher.h"
#include "pipeline/stereo/coarse_guard.h"
#include "pipeline/stereo/disparity_range.h"
#include "pipeline/stereo/matcher_params.h"
#include "pipeline/stereo/search_bands.h"

namespace stepguard {

// Derives the search from depth limits: d = fx * T / Z (eq. 1) for the nearest and
// farthest depth; an automatic SAD window scales the paper's 9 px at 320 px width.
DisparityRange disparity_range_for(const MatcherParams& params, const RectifiedGeometry& geometry);

// SAD block matching on a rectified pair (the seed paper's section 3.3), by the engine the
// params choose: OpenCV's StereoBM over the whole range, or stepguard's BlockMatcher over
// per-row bands. Output is CV_16S disparity in 1/16 px; pixels without a confident match
// hold (min_disparity - 1) * 16.
class StereoMatcher {
 public:
  StereoMatcher(const MatcherParams& params, const RectifiedGeometry& geometry);
  // With the search given directly (pairs without a calibration, such as Middlebury's);
  // the depth limits of params are then unused.
  StereoMatcher(const MatcherParams& params, const DisparityRange& range, cv::Size size);
  ~StereoMatcher();

  // Over the whole range.
  void compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity16);
  // Over the given bands where the engine is guided; StereoBM searches the whole range.
  void compute(const cv::Mat& left, const cv::Mat& right, const SearchBands& bands,
               cv::Mat& disparity16);

  // Whether compute() follows the bands: the guided engine with a coarse guard to catch
  // what lies beyond them (at tiny sizes there is none, and the whole range is searched).
  bool guided() const { return guard_ != nullptr && guard_->available(); }
  const MatcherParams& params() const { return params_; }
  // The bands the last compute() over bands searched, for a guided engine: those given,
  // widened where the coarse pass saw drops (matcher.band_follow_drops). (The whole range
  // before the first.)
  const SearchBands& searched_bands() const { return widened_; }
  const DisparityRange& range() const { return range_; }

  // Columns where a match is possible at all: left of it the right camera does not see
  // what the left one does for any searched disparity.
  const cv::Rect& valid_roi() const { return valid_roi_; }

  // Whether a CV_16S disparity value is a match (not StereoBM's invalid marker).
  bool is_valid(short disparity16) const { return disparity16 >= range_.min_disparity_px * 16; }

 private:
  MatcherParams params_;
  DisparityRange range_;
  cv::Rect valid_roi_;
  cv::Ptr<cv::StereoMatcher> bm_;  // OpenCV's StereoBM or StereoSGBM
  std::unique_ptr<BlockMatcher> block_;
  std::unique_ptr<CoarseGuard> guard_;
  SearchBands full_bands_;
  SearchBands widened_;  // the bands given, widened to the drops the guard saw
};

}  // namespace stepguard
