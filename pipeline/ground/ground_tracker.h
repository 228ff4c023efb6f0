#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include <Eigen/Core>

#include "pipeline/geometry/mount.h"
#include "pipeline/ground/gait_model.h"
#include "pipeline/ground/ground_estimate.h"
#include "pipeline/ground/ground_plane_fitter.h"
#include "pipeline/ground/ground_tracker_params.h"
#include "pipeline/ground/gyro_interval.h"

namespace stepguard {

// Dynamic ground plane recalibration (robotic-sensing-partially-sighted.txt, section 3.2):
// each frame's RANSAC fit, when there is one, corrects a Kalman filter over the camera's
// height, tilt and roll; a fit that jumps further than walking can is rejected; when no
// fit can be used the estimate is predicted from the motion model (the gait model of
// section 2 while walking, otherwise rates that fade over rate_decay_s, so that a gap is
// bridged by holding rather than by extrapolating noise) and, after lost_after_s, falls
// back to the configured mount. Where the frames carry a gyroscope's samples, tilt and
// roll are instead predicted by integrating it (its rates turned into tilt and roll rates,
// attitude_rates()) and each axis's second state is the gyroscope's bias rather than a rate,
// the classic inclinometer filter: the fits then pull both the angle and the bias, and a
// gap is bridged by what the body did, a bump or a stumble the gait model cannot know, not
// by what walking usually does. Each axis is its own position-rate filter: the axes' noises
// are independent, and 2x2 filters cost a Cortex-A8 nothing. A fit that would put the level
// beyond an edge under the user is refused whatever the filter's gate says: one whose tilt or
// roll leaves the gyroscope's or the gait model's prediction, or that leaves the floor seen
// right in front of the user's feet (GroundTrackerParams::attitude_tolerance_deg,
// near_floor_tolerance_m; issue 23). Allocates nothing per frame.
class GroundTracker {
 public:
  // rectified_from_camera turns the gyroscope's rates from the camera's axes into those the
  // fits are in (RectifiedGeometry::rectified_from_camera).
  GroundTracker(const GroundTrackerParams& params, const GaitParams& gait, const Mount& configured,
                const cv::Matx33d& rectified_from_camera = cv::Matx33d::eye());

  // The pose the motion model (and the gyroscope, when gyro holds samples) expects at t_ns,
  // for choosing the fit's region.
  Mount predict(std::int64_t t_ns, const GyroInterval& gyro = {}) const;

  // Fuses one frame's fit (found or not) taken at t_ns, and the gyroscope's samples since
  // the previous frame; returns the frame's estimate.
  const GroundEstimate& update(std::int64_t t_ns, const GroundFit& fit,
                               const GyroInterval& gyro = {});

  const GroundEstimate& estimate() const { return estimate_; }
  const GaitModel& gait() const { return gait_; }

 private:
  // One axis: value and rate (or, while the gyroscope drives it, value and gyroscope
  // bias), with covariance.
  struct Axis {
    Eigen::Vector2d x = Eigen::Vector2d::Zero();
    Eigen::Matrix2d p = Eigen::Matrix2d::Zero();
  };
  void reset(std::int64_t t_ns);
  void predict_axis(Axis& axis, double dt_s, double accel) const;
  void predict_with_gyro(Axis& axis, double rate_dps, double dt_s) const;
  // The mean angular rate (rectified axes) since the frame the filter last took, by
  // difference of the running integrals, so that frames a realtime pipeline dropped lose
  // nothing; nothing when the gyroscope cannot say (no samples, a restart, too short).
  std::optional<cv::Vec3d> gyro_rate(const GyroInterval& gyro, double dt_s) const;
  // Switches the tilt and roll axes' second state between rate and gyroscope bias, keeping
  // the bias and its variance for the next time the gyroscope drives them.
  void enter_gyro_mode(std::int64_t t_ns);
  void leave_gyro_mode(std::int64_t t_ns);
  // The fit's plane agrees with the floor seen right in front of the user's feet.
  bool continues_near_floor(const GroundFit& fit) const;
  static bool gate(const Axis& axis, double measured, double noise, double sigmas);
  static void correct(Axis& axis, double measured, double noise);
  Mount mount_of(const Axis& height, const Axis& tilt, const Axis& roll) const;

  GroundTrackerParams params_;
  Mount configured_;
  GaitModel gait_;
  Axis height_, tilt_, roll_;
  std::int64_t t_ns_ = 0;           // time of the filter's state
  std::int64_t last_fused_ns_ = 0;  // time of the last fused fit
  bool started_ = false;
  double typical_rms_m_ = 0.0;  // running mean of fused fits' RMS residual: the rig's noise
  int fused_fits_ = 0;
  int angle_refusals_ = 0;                // fits in a row refused for their tilt or roll alone
  bool gyro_mode_ = false;                // tilt_ and roll_ hold a bias as their second state
  double bias_dps_[2] = {0.0, 0.0};       // tilt, roll: the bias while not in gyro mode
  double bias_var_[2] = {0.0, 0.0};       // and its variance
  double gyro_rate_dps_[2] = {0.0, 0.0};  // the last interval's bias-corrected rates
  std::int64_t left_gyro_ns_ = 0;         // when gyro mode was left (the bias drifts on)
  cv::Matx33d rectified_from_camera_;
  std::uint64_t gyro_epoch_ = 0;  // the gyroscope's reading at the last frame taken
  std::int64_t gyro_end_ns_ = 0;
  cv::Vec3d gyro_integral_rad_;
  GroundEstimate estimate_;
};

}  // namespace stepguard
