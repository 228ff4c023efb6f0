#pragma once

#include <memory>

#include "pipeline/disparity_frame.h"
#include "pipeline/dropoff_classifier.h"
#include "pipeline/dropoff_params.h"
#include "pipeline/hazard_report.h"
#include "pipeline/matcher_params.h"
#include "pipeline/mount.h"
#include "pipeline/rectifier_params.h"
#include "pipeline/stereo_calibration.h"
#include "pipeline/stereo_frame.h"
#include "pipeline/stereo_matcher.h"
#include "pipeline/stereo_rectifier.h"

namespace stepguard {

// The algorithms of one frame, in order, without threads: match (rectify, reduce to the
// working resolution, disparity) and perceive (drop-off classification). The threaded
// runtime calls match() and perceive() on two stage threads; evaluation calls them in one.
// Each method is used by one thread at a time; none allocates once warmed up (but for
// StereoBM's own buffers).
class StereoStages {
 public:
  StereoStages(const StereoCalibration& calibration, const RectifierParams& rectifier,
               const MatcherParams& matcher, const Mount& mount, const DropOffParams& dropoff);

  void match(const StereoFrame& in, DisparityFrame& out);
  void perceive(const DisparityFrame& in, HazardReport& out);

  const RectifiedGeometry& geometry() const { return rectifier_->geometry(); }
  const StereoMatcher& matcher() const { return *matcher_; }
  const DropOffClassifier& classifier() const { return *classifier_; }
  // The rectified left image of the last match(), at the working resolution.
  const cv::Mat& rectified_left() const { return rectified_left_; }

 private:
  std::unique_ptr<StereoRectifier> rectifier_;
  std::unique_ptr<StereoMatcher> matcher_;
  std::unique_ptr<DropOffClassifier> classifier_;
  cv::Mat rectified_left_, rectified_right_;
};

}  // namespace stepguard
