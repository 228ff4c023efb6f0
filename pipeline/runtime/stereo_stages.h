#pragma once

#include <memory>

#include "pipeline/geometry/mount.h"
#include "pipeline/geometry/stereo_calibration.h"
#include "pipeline/ground/ground_plane_fitter.h"
#include "pipeline/ground/ground_prior.h"
#include "pipeline/ground/ground_tracker.h"
#include "pipeline/ground/ground_tracker_params.h"
#include "pipeline/hazards/accessible_section.h"
#include "pipeline/hazards/dropoff_classifier.h"
#include "pipeline/hazards/dropoff_params.h"
#include "pipeline/hazards/hazard_report.h"
#include "pipeline/hazards/obstacle_detector.h"
#include "pipeline/hazards/staircase_detector.h"
#include "pipeline/health/calibration_monitor.h"
#include "pipeline/health/frame_change.h"
#include "pipeline/health/frozen_camera_detector.h"
#include "pipeline/runtime/disparity_frame.h"
#include "pipeline/runtime/pipeline_params.h"
#include "pipeline/runtime/stereo_frame.h"
#include "pipeline/stereo/depth_to_disparity.h"
#include "pipeline/stereo/matcher_params.h"
#include "pipeline/stereo/rectifier_params.h"
#include "pipeline/stereo/search_bands.h"
#include "pipeline/stereo/stereo_matcher.h"
#include "pipeline/stereo/stereo_rectifier.h"

namespace stepguard {

// The algorithms of one frame, in order, without threads: match (rectify, reduce to the
// working resolution, disparity, searched around the last tracked floor when the matcher
// is guided; where its depth is sparse, the image cue for stairs) and perceive (ground fit
// and tracking, then, against the tracked floor, drop-off classification, obstacles, the
// accessible section and, every staircase.every_n_frames, the staircase model). The threaded
// runtime calls match() and perceive() on two stage threads; evaluation calls them in one.
// A depth camera's frame skips the matcher: its depth becomes the same disparity
// (DepthToDisparity) and the stages after it cannot tell the two apart.
// Each method is used by one thread at a time; none allocates once warmed up (but for
// StereoBM's own buffers).
class StereoStages {
 public:
  explicit StereoStages(const PipelineParams& params);

  void match(const StereoFrame& in, DisparityFrame& out);
  // With defer_staircase, the staircase model is left for model_staircase(), which the
  // threaded runtime calls once the report has gone to the alert stage: the model then never
  // delays a drop-off warning, and the next report carries it (with its frame's time).
  void perceive(const DisparityFrame& in, HazardReport& out, bool defer_staircase = false);
  // Models staircases on `in` if this frame is due (every staircase.every_n_frames), against
  // the floor its perceive() tracked. Returns the time it took (0 when not due).
  std::int64_t model_staircase(const DisparityFrame& in);

  const RectifiedGeometry& geometry() const { return rectifier_->geometry(); }
  const StereoMatcher& matcher() const { return *matcher_; }
  const DropOffClassifier& classifier() const { return *classifier_; }
  // Empty when obstacles.enabled is off.
  const ObstacleDetector* obstacle_detector() const { return obstacles_.get(); }
  // Empty when accessible.enabled is off.
  const AccessibleSection* accessible_section() const { return accessible_.get(); }
  // Empty when staircase.enabled is off.
  const StaircaseDetector* staircase_detector() const { return staircase_.get(); }
  // Training and evaluation read the classifier's height histograms; the service does not.
  void keep_height_histograms(bool on) { classifier_->set_histograms(on); }
  const GroundPlaneFitter& ground_fitter() const { return *fitter_; }
  const GroundTracker& ground_tracker() const { return *tracker_; }
  // The rectified left image of the last match(), at the working resolution.
  const cv::Mat& rectified_left() const { return rectified_left_; }
  // Empty when calibration_check.enabled is off.
  const CalibrationMonitor* calibration_monitor() const { return monitor_.get(); }
  // The disparity error the drop-off margins tolerate at the warning distance, and whether
  // it is at least what the matcher resolves (dropoff.min_resolvable_px): a rig that cannot
  // resolve the margin reads every stereo frame as unknown, "calibration check needed".
  double tolerance_px() const { return tolerance_px_; }
  bool resolves_margin() const { return resolves_margin_; }
  // The rows' correction in force (the check's, or one set here: a persisted one at start).
  const RowOffsetModel& row_correction() const { return rectifier_->row_correction(); }
  void set_row_correction(const RowOffsetModel& correction) {
    rectifier_->set_row_correction(correction);
  }

 private:
  void convert_depth(const StereoFrame& in, DisparityFrame& out);
  void check_calibration(const StereoFrame& in, const Mount* floor, DisparityFrame& out);

  std::unique_ptr<StereoRectifier> rectifier_;
  std::unique_ptr<StereoMatcher> matcher_;
  std::unique_ptr<DropOffClassifier> classifier_;
  std::unique_ptr<ObstacleDetector> obstacles_;    // null when off
  std::unique_ptr<AccessibleSection> accessible_;  // null when off
  std::unique_ptr<StaircaseDetector> staircase_;   // null when off
  std::unique_ptr<StairEdgeCue> edge_cue_;         // null when off
  double edge_cue_below_share_ = 0.0;
  int staircase_every_ = 1;
  std::uint64_t perceived_ = 0;     // frames perceived, for the staircase's rate
  StaircaseModel staircase_model_;  // the last one
  Mount staircase_floor_;           // the floor of the last perceive(), for model_staircase
  std::unique_ptr<GroundPlaneFitter> fitter_;
  std::unique_ptr<GroundTracker> tracker_;
  std::unique_ptr<DepthToDisparity> depth_;  // built on the first depth frame
  bool track_ground_;
  FloorBandParams band_params_;
  GroundPrior prior_;
  SearchBands bands_;
  cv::Mat rectified_left_, rectified_right_;
  FrameChange left_change_{8}, right_change_{8};  // every 8th pixel of every 8th row
  std::unique_ptr<CalibrationMonitor> monitor_;   // null when off
  bool correct_rows_ = false;
  double tolerance_px_ = 0.0;
  bool resolves_margin_ = true;
  FrozenCameraDetector frozen_;
  double same_change_grey_;
  int same_run_ = 0;  // pairs in a row that repeated their previous image
  double moving_rate_rad_s_;
};

}  // namespace stepguard
