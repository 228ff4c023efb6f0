#include "pipeline/stereo/stereo_matcher.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stepguard {

DisparityRange disparity_range_for(const MatcherParams& params, const RectifiedGeometry& geometry) {
  const double f_t = geometry.fx_px * geometry.baseline_m;
  const int d_max = static_cast<int>(std::ceil(f_t / params.min_depth_m));
  const int d_min = std::max(0, static_cast<int>(std::floor(f_t / params.max_depth_m)));
  DisparityRange range;
  range.min_disparity_px = d_min;
  range.num_disparities = std::max(16, (d_max - d_min + 1 + 15) / 16 * 16);
  if (params.block_size_px > 0) {
    range.block_size_px = params.block_size_px;
  } else {
    const int scaled = static_cast<int>(std::lround(9.0 * geometry.size.width / 320.0));
    range.block_size_px = std::clamp(scaled | 1, 5, 21);
  }
  return range;
}

StereoMatcher::StereoMatcher(const MatcherParams& params, const RectifiedGeometry& geometry)
    : StereoMatcher(params, disparity_range_for(params, geometry), geometry.size) {}

StereoMatcher::StereoMatcher(const MatcherParams& params, const DisparityRange& range,
                             cv::Size size)
    : params_(params), range_(range) {
  const RectifiedGeometry geometry{size, 0.0, 0.0, 0.0, 0.0, 0.0};
  const int half = range_.block_size_px / 2;
  const int x0 = range_.min_disparity_px + range_.num_disparities - 1 + half;
  const int width = geometry.size.width - x0 - half;
  if (width < geometry.size.width / 4) {
    throw std::invalid_argument(
        "disparity search " + std::to_string(range_.min_disparity_px) + ".." +
        std::to_string(range_.min_disparity_px + range_.num_disparities - 1) +
        " px leaves too few matchable columns at width " + std::to_string(geometry.size.width) +
        "; raise matcher.min_depth_m");
  }
  valid_roi_ = cv::Rect(x0, half, width, geometry.size.height - 2 * half);
  full_bands_.set_full(range_, size.height);
  widened_ = full_bands_;  // sized here, so that no frame allocates it
  if (params.engine == MatcherEngine::kGuidedBm) {
    block_ = std::make_unique<BlockMatcher>(params, range_, size);
    guard_ = std::make_unique<CoarseGuard>(params, range_, size);
    return;
  }
  if (params.engine == MatcherEngine::kOpenCvSgbm) {
    // The smoothness penalties OpenCV's documentation suggests for one channel.
    const int area = range_.block_size_px * range_.block_size_px;
    bm_ = cv::StereoSGBM::create(range_.min_disparity_px, range_.num_disparities,
                                 range_.block_size_px, 8 * area, 32 * area, -1,
                                 params.prefilter_cap, params.uniqueness_ratio,
                                 params.speckle_window_px, params.speckle_range_px);
    return;
  }
  const cv::Ptr<cv::StereoBM> bm =
      cv::StereoBM::create(range_.num_disparities, range_.block_size_px);
  bm->setMinDisparity(range_.min_disparity_px);
  bm->setUniquenessRatio(params.uniqueness_ratio);
  bm->setTextureThreshold(params.texture_threshold);
  bm->setPreFilterCap(params.prefilter_cap);
  bm->setSpeckleWindowSize(params.speckle_window_px);
  bm->setSpeckleRange(params.speckle_range_px);
  bm_ = bm;
}

StereoMatcher::~StereoMatcher() = default;

void StereoMatcher::compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity16) {
  compute(left, right, full_bands_, disparity16);
}

void StereoMatcher::compute(const cv::Mat& left, const cv::Mat& right, const SearchBands& bands,
                            cv::Mat& disparity16) {
  if (block_) {
    if (!guided() || &bands == &full_bands_) {
      block_->compute(left, right, full_bands_, disparity16);
      return;
    }
    guard_->match(left, right);
    widened_.lo.assign(bands.lo.begin(), bands.lo.end());  // sized once: no allocation
    widened_.hi.assign(bands.hi.begin(), bands.hi.end());
    if (params_.band_follow_drops) {
      guard_->widen(valid_roi_, widened_);
    }
    block_->compute(left, right, widened_, disparity16);
    guard_->apply(widened_, valid_roi_, disparity16);
  } else {
    bm_->compute(left, right, disparity16);
  }
}

}  // namespace stepguard
