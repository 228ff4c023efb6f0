#pragma once

#include <memory>

#include <opencv2/core.hpp>

#include "pipeline/stereo/area_reducer.h"
#include "pipeline/stereo/block_matcher.h"
#include "pipeline/stereo/disparity_range.h"
#include "pipeline/stereo/matcher_params.h"
#include "pipeline/stereo/search_bands.h"

namespace stepguard {

// Guards the ground-guided search against points beyond its band. A wall, a person or a
// deep stairwell has no true match inside the band around the floor, and a band-limited
// matcher would give such a pixel a noisy disparity inside the band: a height near the
// floor, or below it (a drop-off alarm at a wall). The guard matches the pair at 1/factor
// of the working size over the whole range (factor 4: 1/16 of the pixels and 1/4 of the
// disparities, about 1/64 of a full search), and where that coarse disparity lies beyond
// a row's band by more than its own precision, the fine result is replaced by it: the
// point is reported deeper or taller than the band, at coarse precision, as the hazards
// need. A coarse-to-fine search in the spirit of the seed paper's resolution study
// (section 5.2: at a quarter of the resolution drop-offs are still found).
class CoarseGuard {
 public:
  // Chooses the largest factor of 4 and 2 at which the coarse matcher still has columns
  // to match; without one, available() is false and the caller searches the whole range.
  CoarseGuard(const MatcherParams& params, const DisparityRange& range, cv::Size size);
  CoarseGuard(const CoarseGuard&) = delete;
  CoarseGuard& operator=(const CoarseGuard&) = delete;
  ~CoarseGuard();

  bool available() const { return matcher_ != nullptr; }
  int factor() const { return factor_; }

  // Matches the pair at the coarse size over the whole range; widen() and apply() use it.
  void match(const cv::Mat& left, const cv::Mat& right);
  // Coarse to fine: lowers each row's band to the deeper points the coarse match saw in
  // `roi`'s columns, when at least kDropPixels coarse pixels of the row lie below it (fewer
  // are taken as the coarse match's own errors), to the kDropPixels-th deepest less
  // `factor` px, the coarse precision, and no lower than the fine range (points beyond
  // matcher.max_depth_m are no drop the fine search could match). Only deeper: points
  // taller than the band (a wall, a person) fill many rows, and the obstacles they are
  // need no more than the coarse precision.
  void widen(const cv::Rect& roi, SearchBands& bands) const;
  // Overrides in disparity16 (fine, CV_16S 1/16 px) every pixel of `roi` whose coarse
  // disparity lies outside its row's band by more than `factor` px.
  void apply(const SearchBands& bands, const cv::Rect& roi, cv::Mat& disparity16) const;

  static constexpr int kDropPixels = 4;

 private:
  int factor_ = 0;
  int fine_min_px_ = 0;  // the fine range's smallest disparity
  std::unique_ptr<AreaReducer> reducer_;
  std::unique_ptr<BlockMatcher> matcher_;
  DisparityRange coarse_range_;
  SearchBands coarse_bands_;
  cv::Mat coarse_left_, coarse_right_, coarse16_;
};

}  // namespace stepguard
