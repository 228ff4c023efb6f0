#include "pipeline/stereo_stages.h"

#include "pipeline/clock.h"

namespace stepguard {

StereoStages::StereoStages(const StereoCalibration& calibration, const RectifierParams& rectifier,
                           const MatcherParams& matcher, const Mount& mount,
                           const DropOffParams& dropoff)
    : rectifier_(std::make_unique<StereoRectifier>(calibration, rectifier)),
      matcher_(std::make_unique<StereoMatcher>(matcher, rectifier_->geometry())),
      classifier_(std::make_unique<DropOffClassifier>(dropoff, rectifier_->geometry(), mount)) {
  rectified_left_.create(rectifier_->geometry().size, CV_8UC1);
  rectified_right_.create(rectifier_->geometry().size, CV_8UC1);
}

void StereoStages::match(const StereoFrame& in, DisparityFrame& out) {
  const std::int64_t start = monotonic_ns();
  rectifier_->rectify(in.left, in.right, rectified_left_, rectified_right_);
  matcher_->compute(rectified_left_, rectified_right_, out.disparity16);
  out.index = in.index;
  out.t_ns = in.t_ns;
  out.t_mono_ns = in.t_mono_ns;
  out.match_ns = monotonic_ns() - start;
}

void StereoStages::perceive(const DisparityFrame& in, HazardReport& out) {
  const std::int64_t start = monotonic_ns();
  out.dropoff = classifier_->classify(in.disparity16, matcher_->valid_roi(),
                                      matcher_->range().min_disparity_px * 16);
  const HeightHistogram& lower = classifier_->lower_histogram();
  const HeightHistogram& upper = classifier_->upper_histogram();
  const std::uint32_t pixels = lower.pixels + upper.pixels;
  out.valid_depth_share = pixels ? static_cast<double>(lower.valid + upper.valid) / pixels : 0.0;
  out.frame_index = in.index;
  out.t_ns = in.t_ns;
  out.t_mono_ns = in.t_mono_ns;
  out.match_ns = in.match_ns;
  out.perceive_ns = monotonic_ns() - start;
}

}  // namespace stepguard
