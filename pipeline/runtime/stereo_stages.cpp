#include "pipeline/runtime/stereo_stages.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "pipeline/health/calibration_tolerance.h"
#include "pipeline/runtime/clock.h"

namespace stepguard {

StereoStages::StereoStages(const PipelineParams& p)
    : rectifier_(std::make_unique<StereoRectifier>(p.calibration, p.rectifier)),
      matcher_(std::make_unique<StereoMatcher>(p.matcher, rectifier_->geometry())),
      classifier_(std::make_unique<DropOffClassifier>(p.dropoff, rectifier_->geometry(), p.mount)),
      obstacles_(p.obstacles.enabled
                     ? std::make_unique<ObstacleDetector>(p.obstacles, rectifier_->geometry())
                     : nullptr),
      accessible_(p.accessible.enabled
                      ? std::make_unique<AccessibleSection>(p.accessible, rectifier_->geometry())
                      : nullptr),
      staircase_(p.staircase.enabled
                     ? std::make_unique<StaircaseDetector>(p.staircase, rectifier_->geometry())
                     : nullptr),
      edge_cue_(p.staircase.enabled && p.staircase.image_cue
                    ? std::make_unique<StairEdgeCue>(StairEdgeParams{})
                    : nullptr),
      edge_cue_below_share_(p.staircase.image_cue_below_share),
      staircase_every_(std::max(1, p.staircase.every_n_frames)),
      fitter_(std::make_unique<GroundPlaneFitter>(p.ground_fit, rectifier_->geometry(), p.mount)),
      tracker_(std::make_unique<GroundTracker>(p.ground, p.gait, p.mount,
                                               rectifier_->geometry().rectified_from_camera)),
      track_ground_(p.ground.enabled),
      band_params_{p.mount.camera_height_m, p.matcher.band_drop_m, p.matcher.band_rise_m},
      prior_(p.mount),
      correct_rows_(p.calibration_check.correct),
      frozen_(p.frozen),
      same_change_grey_(p.frozen.same_change_grey),
      moving_rate_rad_s_(p.frozen.moving_rate_dps * std::numbers::pi / 180.0) {
  tolerance_px_ =
      disparity_tolerance_px(rectifier_->geometry(), p.mount, p.dropoff.warning_distance_m,
                             std::min(p.dropoff.t_gl_margin_m, p.dropoff.t_gu_margin_m));
  resolves_margin_ = tolerance_px_ >= p.dropoff.min_resolvable_px;
  if (p.calibration_check.enabled) {
    monitor_ = std::make_unique<CalibrationMonitor>(p.calibration_check, RowAlignmentParams{},
                                                    rectifier_->geometry(),
                                                    p.calibration.image_size, tolerance_px_);
  }
  bands_.set_full(matcher_->range(), rectifier_->geometry().size.height);
  rectified_left_.create(rectifier_->geometry().size, CV_8UC1);
  rectified_right_.create(rectifier_->geometry().size, CV_8UC1);
}

void StereoStages::match(const StereoFrame& in, DisparityFrame& out) {
  const std::int64_t start = monotonic_ns();
  out.index = in.index;
  out.t_ns = in.t_ns;
  out.t_mono_ns = in.t_mono_ns;
  out.gyro = in.gyro;
  out.mean_grey = -1.0;  // a depth camera sees in the dark: darkness does not explain it
  out.image_stairs = StairEdgeResult{};  // (a depth camera's frames skip the image cue)
  // A frozen camera is told by its views' change; a depth camera's grey view alone.
  const double left_change = left_change_.update(in.left);
  const double right_change = in.depth.empty() ? right_change_.update(in.right) : left_change;
  out.frame_change_grey = std::min(left_change, right_change);
  if (!in.depth.empty()) {
    out.calibration = CalibrationHealth{};  // a depth camera has no rows to align
    out.calibration.warming_up = false;
    convert_depth(in, out);
    out.match_ns = monotonic_ns() - start;
    return;
  }
  out.valid_roi = matcher_->valid_roi();
  rectifier_->rectify(in.left, in.right, rectified_left_, rectified_right_);
  out.rectify_ns = monotonic_ns() - start;
  // cv::mean sums in place (no allocation): about 20 us at 320x240.
  out.mean_grey = cv::mean(rectified_left_)[0];
  out.searched_share = 1.0;
  Mount floor;
  const bool floor_known = prior_.latest(floor);
  if (matcher_->guided() && floor_known) {
    FloorBandParams band = band_params_;
    band.camera_height_m = floor.camera_height_m;
    const cv::Rect& roi = matcher_->valid_roi();
    floor_search_bands(floor_disparity_plane(floor, rectifier_->geometry()), band,
                       matcher_->range(), roi.x, roi.x + roi.width - 1, bands_);
    matcher_->compute(rectified_left_, rectified_right_, bands_, out.disparity16);
    out.searched_share = searched_share(matcher_->searched_bands(), matcher_->range());
  } else {
    // OpenCV's StereoBM, or the ground lost: the whole range.
    matcher_->compute(rectified_left_, rectified_right_, out.disparity16);
  }
  out.image_stairs = StairEdgeResult{};
  if (edge_cue_) {
    // Where the matcher read little of the floor, the image may still show stair edges.
    const cv::Rect& roi = out.valid_roi;
    const int min_d16 = matcher_->range().min_disparity_px * 16;
    int valid = 0, read = 0;
    for (int v = roi.y + roi.height / 3; v < roi.y + roi.height; v += 2) {
      const auto* row = out.disparity16.ptr<std::int16_t>(v);
      for (int u = roi.x; u < roi.x + roi.width; u += 2) {
        valid += row[u] >= min_d16;
        ++read;
      }
    }
    if (read > 0 && valid < edge_cue_below_share_ * read) {
      out.image_stairs = edge_cue_->detect(rectified_left_);
    }
  }
  check_calibration(in, floor_known ? &floor : nullptr, out);
  if (!resolves_margin_) {
    out.calibration.state = CalibrationState::kNeedsCheck;
    out.calibration.unresolvable = true;
    out.calibration.tolerance_px = tolerance_px_;
    out.calibration.warming_up = false;
  }
  out.match_ns = monotonic_ns() - start;
}

void StereoStages::check_calibration(const StereoFrame& in, const Mount* floor,
                                     DisparityFrame& out) {
  if (!monitor_) {
    out.calibration = CalibrationHealth{};
    return;
  }
  if (monitor_->due(in.t_ns)) {
    DisparityPlane plane;
    if (floor != nullptr) {
      plane = floor_disparity_plane(*floor, rectifier_->geometry());
    }
    const CalibrationHealth& health =
        monitor_->check(in.t_ns, rectified_left_, rectified_right_, out.disparity16, out.valid_roi,
                        matcher_->range().min_disparity_px * 16,
                        floor != nullptr ? &plane : nullptr, rectifier_->row_correction());
    // The correction follows the measurement once it moves by more than the check resolves;
    // it applies from the next pair.
    if (correct_rows_ && health.state != CalibrationState::kNeedsCheck &&
        health.state != CalibrationState::kUnchecked) {
      const RowOffsetModel& now = rectifier_->row_correction();
      const RowOffsetModel change{health.correction.shift_px - now.shift_px,
                                  health.correction.rotation - now.rotation,
                                  health.correction.scale - now.scale};
      // (0.1 px: what the check resolves; finer moves would rebuild the maps every look.)
      if (change.max_abs_px(in.left.size()) > 0.1) {
        rectifier_->set_row_correction(health.correction);
      }
    }
  }
  out.calibration = monitor_->health();
  out.calibration.correction = rectifier_->row_correction();
}

void StereoStages::convert_depth(const StereoFrame& in, DisparityFrame& out) {
  const std::int64_t start = monotonic_ns();
  if (!in.left.empty()) {
    // The grey view keeps the working resolution's image for the stages that look at it.
    rectifier_->reduce_left(in.left, rectified_left_);
  } else {
    rectified_left_.setTo(0);  // no image with this frame: none, rather than an old one
  }
  out.rectify_ns = monotonic_ns() - start;
  if (!depth_ || depth_->depth_size() != in.depth.size()) {
    depth_ = std::make_unique<DepthToDisparity>(in.depth.size(), rectifier_->geometry(),
                                                matcher_->range().min_disparity_px);
  }
  depth_->convert(in.depth, in.depth_units_per_m, out.disparity16);
  // Nothing was searched, and every pixel could hold a reading.
  out.searched_share = 0.0;
  out.valid_roi = cv::Rect(cv::Point(0, 0), rectifier_->geometry().size);
}

std::int64_t StereoStages::model_staircase(const DisparityFrame& in) {
  // The staircase model may run at a lower rate than the drop-off classifier; the frames it
  // skips carry the last model (with the time of the frame it was made on).
  const bool due = staircase_ && perceived_ % static_cast<std::uint64_t>(staircase_every_) == 0;
  ++perceived_;
  if (!due) {
    return 0;
  }
  const std::int64_t start = monotonic_ns();
  staircase_model_ = staircase_->detect(in.disparity16, in.valid_roi,
                                        matcher_->range().min_disparity_px * 16, staircase_floor_);
  staircase_model_.t_ns = in.t_ns;
  return monotonic_ns() - start;
}

void StereoStages::perceive(const DisparityFrame& in, HazardReport& out, bool defer_staircase) {
  const std::int64_t start = monotonic_ns();
  const int min_d16 = matcher_->range().min_disparity_px * 16;
  if (track_ground_) {
    // Dynamic ground plane recalibration: fit where the motion model expects the floor,
    // fuse, and classify against the result (robotic-sensing section 3.2).
    const GroundFit& fit =
        fitter_->fit(in.disparity16, in.valid_roi, min_d16, tracker_->predict(in.t_ns, in.gyro));
    out.ground = tracker_->update(in.t_ns, fit, in.gyro);
    if (!classifier_->set_mount(out.ground.mount)) {
      out.ground.mount = classifier_->mount();  // a pose whose bands would vanish: keep the last
    }
  } else {
    out.ground = tracker_->estimate();
  }
  prior_.publish(out.ground);
  out.ground_ns = monotonic_ns() - start;
  out.dropoff = classifier_->classify(in.disparity16, in.valid_roi, min_d16);
  // A frozen camera, or a rig the calibration check cannot vouch for, is not read: its
  // frame is unknown, neither danger nor safe (the arbiter raises their faults).
  const bool turning =
      in.gyro.samples >= 2 && cv::norm(in.gyro.mean_rate_rad_s()) > moving_rate_rad_s_;
  const bool moving =
      turning || out.ground.gait == GaitState::kWalking || out.ground.gait == GaitState::kUnsteady;
  out.camera_frozen = frozen_.update(in.t_ns, in.frame_change_grey, moving);
  // The same image again and again while the gyroscope says the rig turns says nothing new,
  // before the detector's time is up too: it must not vote (a stale view of a safe floor, or
  // of a danger passed). Only the gyroscope: the gait model lags a walker who has stopped.
  // From the third repeat: one or two are a coincidence of the pose (a rendered walk's stop),
  // which the arbiter's k of n outvotes.
  const bool same = in.frame_change_grey >= 0.0 && in.frame_change_grey < same_change_grey_;
  same_run_ = same ? same_run_ + 1 : 0;
  const bool stale = turning && same_run_ >= 3;
  out.frame_change_grey = in.frame_change_grey;
  out.calibration = in.calibration;
  const bool rig_unread = in.calibration.state == CalibrationState::kNeedsCheck ||
                          (monitor_ && in.calibration.state == CalibrationState::kUnchecked &&
                           in.calibration.warming_up);
  if (out.camera_frozen || stale || rig_unread) {
    out.dropoff.state = DropOffState::kUnknown;
  }
  const HeightHistogram& lower = classifier_->lower_histogram();
  const HeightHistogram& upper = classifier_->upper_histogram();
  const std::uint32_t pixels = lower.pixels + upper.pixels;
  out.valid_depth_share = pixels ? static_cast<double>(lower.valid + upper.valid) / pixels : 0.0;
  if (obstacles_) {
    const std::int64_t obstacles_start = monotonic_ns();
    out.obstacles = obstacles_->detect(in.disparity16, in.valid_roi, min_d16, out.ground.mount);
    out.obstacles_ns = monotonic_ns() - obstacles_start;
  } else {
    out.obstacles = ObstacleReport{};
    out.obstacles_ns = 0;
  }
  if (accessible_) {
    const std::int64_t accessible_start = monotonic_ns();
    out.free_path = accessible_->compute(in.disparity16, in.valid_roi, min_d16, out.ground.mount);
    out.free_path_ns = monotonic_ns() - accessible_start;
  } else {
    out.free_path = FreePath{};
    out.free_path_ns = 0;
  }
  staircase_floor_ = out.ground.mount;
  out.staircase_ns = defer_staircase ? 0 : model_staircase(in);
  out.staircase = staircase_model_;
  if (out.staircase.direction == StairDirection::kNone && in.image_stairs.possible) {
    // No steps in the depth, but their edges in the image: possible stairs, distance unknown.
    out.staircase = StaircaseModel{};
    out.staircase.direction = StairDirection::kPossible;
    out.staircase.steps = in.image_stairs.lines;
    out.staircase.distance_m = -1.0;
    const RectifiedGeometry& g = rectifier_->geometry();
    out.staircase.bearing_deg =
        std::atan((in.image_stairs.centre_u_px - g.cx_px) / g.fx_px) * 180.0 / std::numbers::pi;
    out.staircase.t_ns = in.t_ns;
  }
  out.frame_index = in.index;
  out.mean_grey = in.mean_grey;
  out.t_ns = in.t_ns;
  out.t_mono_ns = in.t_mono_ns;
  out.match_ns = in.match_ns;
  out.perceive_ns = monotonic_ns() - start;
}

}  // namespace stepguard
