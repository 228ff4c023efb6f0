#include "pipeline/ground/ground_tracker.h"

#include <algorithm>
#include <cmath>

#include "pipeline/geometry/ground_geometry.h"

namespace stepguard {

namespace {

// In gyro mode, this many fits in a row refused for their angles alone reopen the angles'
// uncertainty by kReopenSigmaDeg (see update()).
constexpr int kRefusalsToReopen = 3;
constexpr double kReopenSigmaDeg = 3.0;

// The uncertainty of a fresh (or reset) estimate: the configured mount is a guess good to
// some centimetres and degrees, and its rates are unknown.
constexpr double kInitialHeightSigmaM = 0.05, kInitialHeightRateSigma = 0.3;
constexpr double kInitialAngleSigmaDeg = 8.0, kInitialAngleRateSigma = 40.0;

// Fewer valid points than this in front of the user's feet say nothing about the floor there
// (a bare patch of floor, or rows outside the matcher's view): the near-floor test is not made.
constexpr int kMinNearFloorPoints = 10;
constexpr double kNearFloorSigmas = 3.0;

}  // namespace

std::string_view to_string(GroundState state) {
  switch (state) {
    case GroundState::kFixed:
      return "fixed";
    case GroundState::kTracked:
      return "tracked";
    case GroundState::kPredicted:
      return "predicted";
    case GroundState::kLost:
      return "lost";
  }
  return "?";
}

std::string_view to_string(GroundRejection rejection) {
  switch (rejection) {
    case GroundRejection::kNone:
      return "none";
    case GroundRejection::kStraddle:
      return "straddle";
    case GroundRejection::kNearFloor:
      return "near floor";
    case GroundRejection::kAttitude:
      return "attitude";
    case GroundRejection::kJump:
      return "jump";
  }
  return "?";
}

GroundTracker::GroundTracker(const GroundTrackerParams& params, const GaitParams& gait,
                             const Mount& configured, const cv::Matx33d& rectified_from_camera)
    : params_(params),
      configured_(configured),
      gait_(gait),
      rectified_from_camera_(rectified_from_camera) {
  estimate_.mount = configured;
  estimate_.state = params.enabled ? GroundState::kLost : GroundState::kFixed;
  const double bias_var = params.gyro_bias_sigma_dps * params.gyro_bias_sigma_dps;
  bias_var_[0] = bias_var_[1] = bias_var;
  reset(0);
}

void GroundTracker::reset(std::int64_t t_ns) {
  // The gyroscope's bias outlives a lost ground: it belongs to the sensor, not the pose.
  const bool gyro = gyro_mode_;
  if (gyro) {
    leave_gyro_mode(t_ns);
  }
  const auto set = [](Axis& axis, double value, double sigma, double rate_sigma) {
    axis.x = Eigen::Vector2d(value, 0.0);
    axis.p = Eigen::Vector2d(sigma * sigma, rate_sigma * rate_sigma).asDiagonal();
  };
  set(height_, configured_.camera_height_m, kInitialHeightSigmaM, kInitialHeightRateSigma);
  set(tilt_, configured_.tilt_deg, kInitialAngleSigmaDeg, kInitialAngleRateSigma);
  set(roll_, configured_.roll_deg, kInitialAngleSigmaDeg, kInitialAngleRateSigma);
  t_ns_ = t_ns;
  if (gyro) {
    enter_gyro_mode(t_ns);
  }
}

void GroundTracker::enter_gyro_mode(std::int64_t t_ns) {
  if (gyro_mode_) {
    return;
  }
  // The bias went on wandering while the gyroscope was not used.
  const double away_s = std::max(0.0, static_cast<double>(t_ns - left_gyro_ns_) * 1e-9);
  const double drift = params_.gyro_bias_drift_dps;
  Axis* axes[2] = {&tilt_, &roll_};
  for (int i = 0; i < 2; ++i) {
    bias_var_[i] = std::min(bias_var_[i] + drift * drift * away_s,
                            params_.gyro_bias_sigma_dps * params_.gyro_bias_sigma_dps);
    axes[i]->x(1) = bias_dps_[i];
    axes[i]->p(0, 1) = axes[i]->p(1, 0) = 0.0;
    axes[i]->p(1, 1) = bias_var_[i];
  }
  gyro_mode_ = true;
}

void GroundTracker::leave_gyro_mode(std::int64_t t_ns) {
  if (!gyro_mode_) {
    return;
  }
  left_gyro_ns_ = t_ns;
  Axis* axes[2] = {&tilt_, &roll_};
  for (int i = 0; i < 2; ++i) {
    bias_dps_[i] = axes[i]->x(1);
    bias_var_[i] = axes[i]->p(1, 1);
    // The rate goes on from what the gyroscope last measured, as uncertain as a fresh one.
    axes[i]->x(1) = gyro_rate_dps_[i];
    axes[i]->p(0, 1) = axes[i]->p(1, 0) = 0.0;
    axes[i]->p(1, 1) = kInitialAngleRateSigma * kInitialAngleRateSigma;
  }
  gyro_mode_ = false;
}

std::optional<cv::Vec3d> GroundTracker::gyro_rate(const GyroInterval& gyro, double dt_s) const {
  if (!params_.use_gyro || gyro.epoch == 0 || gyro.epoch != gyro_epoch_ ||
      gyro.end_ns <= gyro_end_ns_ || dt_s <= 0.0) {
    return std::nullopt;
  }
  // Covering less than half the time since the last frame (the IMU stalled) says too
  // little about it.
  const double span_s = static_cast<double>(gyro.end_ns - gyro_end_ns_) * 1e-9;
  if (span_s < 0.5 * dt_s) {
    return std::nullopt;
  }
  return rectified_from_camera_ * ((gyro.integral_rad - gyro_integral_rad_) * (1.0 / span_s));
}

void GroundTracker::predict_axis(Axis& axis, double dt_s, double accel) const {
  // A rate that fades (first-order Gauss-Markov, time constant tau) driven by white-noise
  // acceleration of spectral density accel^2; Q is the constant-rate model's,
  // q [dt^3/3 dt^2/2; dt^2/2 dt], a close bound for dt << tau.
  const double tau = params_.rate_decay_s;
  const double fade = std::exp(-dt_s / tau);
  Eigen::Matrix2d f;
  f << 1.0, tau * (1.0 - fade), 0.0, fade;
  const double q = accel * accel;
  Eigen::Matrix2d noise;
  noise << q * dt_s * dt_s * dt_s / 3.0, q * dt_s * dt_s / 2.0, q * dt_s * dt_s / 2.0, q * dt_s;
  axis.x = f * axis.x;
  axis.p = f * axis.p * f.transpose() + noise;
}

void GroundTracker::predict_with_gyro(Axis& axis, double rate_dps, double dt_s) const {
  // angle += (measured rate - bias) dt; the bias is a random walk. The angle's uncertainty
  // grows with the rate's error over the interval, not with walking's acceleration.
  Eigen::Matrix2d f;
  f << 1.0, -dt_s, 0.0, 1.0;
  axis.x(0) += (rate_dps - axis.x(1)) * dt_s;
  // Only the rate's error: the gyroscope cannot see the floor's own slope change under the
  // camera (onto a ramp), which update() meets by reopening the angles after refusals. A
  // standing allowance for it let the biased fits at the edge of a bare patch of floor
  // pull the tilt 1.5 deg off before the gap (0.20 deg RMS over the gap without it, 1.67
  // with 8 deg/s, 0.82 with 2 deg/s).
  const double rate_error_sq = params_.gyro_noise_dps * params_.gyro_noise_dps * dt_s * dt_s;
  const double drift = params_.gyro_bias_drift_dps;
  axis.p = f * axis.p * f.transpose();
  axis.p(0, 0) += rate_error_sq;
  axis.p(1, 1) += drift * drift * dt_s;
}

bool GroundTracker::continues_near_floor(const GroundFit& fit) const {
  // The floor the user stands on is seen in the region's nearest rows; a plane that passes
  // more than near_floor_tolerance_m above or below it there is another level (the one
  // beyond an edge, or a straddle of both), however close it passes to the camera's height,
  // and so is one that crosses the floor seen there at another tilt or roll (the level
  // below filling the nearest rows too, crossed by a plane tilted to pass the height check).
  // With too little seen there, the height and attitude tests stand alone.
  if (params_.near_floor_tolerance_m <= 0.0 || fit.near_points < kMinNearFloorPoints) {
    return true;
  }
  if (std::abs(fit.near_offset_m) > params_.near_floor_tolerance_m) {
    return false;
  }
  // The near rows span little depth: their own plane's angles are allowed their standard
  // error, kNearFloorSigmas of it, on top of the attitude tolerance.
  const double tolerance = params_.attitude_tolerance_deg;
  return !fit.near_floor_seen || tolerance <= 0.0 ||
         (std::abs(fit.near_floor.tilt_deg - fit.mount.tilt_deg) <=
              tolerance + kNearFloorSigmas * fit.near_tilt_sigma_deg &&
          std::abs(fit.near_floor.roll_deg - fit.mount.roll_deg) <=
              tolerance + kNearFloorSigmas * fit.near_roll_sigma_deg);
}

bool GroundTracker::gate(const Axis& axis, double measured, double noise, double sigmas) {
  const double innovation = measured - axis.x(0);
  const double variance = axis.p(0, 0) + noise * noise;
  return innovation * innovation <= sigmas * sigmas * variance;
}

void GroundTracker::correct(Axis& axis, double measured, double noise) {
  const double variance = axis.p(0, 0) + noise * noise;
  const Eigen::Vector2d gain = axis.p.col(0) / variance;
  axis.x += gain * (measured - axis.x(0));
  // Joseph-free form is fine here: the scalar update keeps P symmetric up to rounding.
  axis.p -= gain * axis.p.row(0);
}

Mount GroundTracker::mount_of(const Axis& height, const Axis& tilt, const Axis& roll) const {
  Mount mount = configured_;
  mount.camera_height_m = height.x(0);
  mount.tilt_deg = tilt.x(0);
  mount.roll_deg = roll.x(0);
  return mount;
}

Mount GroundTracker::predict(std::int64_t t_ns, const GyroInterval& gyro) const {
  if (!params_.enabled || !started_ || estimate_.state == GroundState::kLost) {
    return configured_;
  }
  const double dt = std::max<double>(0.0, static_cast<double>(t_ns - t_ns_) * 1e-9);
  Axis height = height_, tilt = tilt_, roll = roll_;
  predict_axis(height, dt, params_.height_accel_mps2);
  if (const std::optional<cv::Vec3d> rate = gyro_rate(gyro, dt)) {
    const AttitudeRates rates = attitude_rates(mount_of(height_, tilt_, roll_), *rate);
    // In gyro mode the second state is the bias; otherwise no bias is known beyond the kept one.
    const double bias[2] = {gyro_mode_ ? tilt.x(1) : bias_dps_[0],
                            gyro_mode_ ? roll.x(1) : bias_dps_[1]};
    tilt.x(0) += (rates.tilt_dps - bias[0]) * dt;
    roll.x(0) += (rates.roll_dps - bias[1]) * dt;
    return mount_of(height, tilt, roll);
  }
  if (gyro_mode_) {
    // As update() will: the rates go on from the gyroscope's last (leave_gyro_mode).
    tilt.x(1) = gyro_rate_dps_[0];
    roll.x(1) = gyro_rate_dps_[1];
  }
  predict_axis(tilt, dt, params_.angle_accel_dps2);
  predict_axis(roll, dt, params_.angle_accel_dps2);
  if (params_.use_gait) {
    if (const auto attitude = gait_.predict(t_ns)) {
      tilt.x(0) = attitude->pitch_deg;
      roll.x(0) = attitude->roll_deg;
    }
  }
  return mount_of(height, tilt, roll);
}

const GroundEstimate& GroundTracker::update(std::int64_t t_ns, const GroundFit& fit,
                                            const GyroInterval& gyro) {
  GroundEstimate& e = estimate_;
  e.fit_found = fit.found;
  e.fit_rejected = false;
  e.rejection = GroundRejection::kNone;
  e.refusal = fit.refusal;
  e.inlier_share = fit.inlier_share;
  if (!params_.enabled) {
    e.state = GroundState::kFixed;
    e.mount = configured_;
    return e;
  }
  if (!started_) {
    started_ = true;
    reset(t_ns);
    // Until a first fit is fused the ground is as lost as after a long gap.
    last_fused_ns_ = t_ns - static_cast<std::int64_t>(params_.lost_after_s * 1e9) - 1;
  }
  const double dt = std::max<double>(0.0, static_cast<double>(t_ns - t_ns_) * 1e-9);
  // Where the axes were: a frame without a usable fit holds them (see below).
  const double held[3] = {height_.x(0), tilt_.x(0), roll_.x(0)};
  predict_axis(height_, dt, params_.height_accel_mps2);
  const std::optional<cv::Vec3d> rate = gyro_rate(gyro, dt);
  if (gyro.epoch != 0) {
    gyro_epoch_ = gyro.epoch, gyro_end_ns_ = gyro.end_ns, gyro_integral_rad_ = gyro.integral_rad;
  }
  const bool gyro_used = rate.has_value();
  if (gyro_used) {
    // The rates at the pose the interval started from (they change little within it).
    const AttitudeRates rates = attitude_rates(mount_of(height_, tilt_, roll_), *rate);
    enter_gyro_mode(t_ns);
    predict_with_gyro(tilt_, rates.tilt_dps, dt);
    predict_with_gyro(roll_, rates.roll_dps, dt);
    gyro_rate_dps_[0] = rates.tilt_dps - tilt_.x(1);
    gyro_rate_dps_[1] = rates.roll_dps - roll_.x(1);
  } else {
    leave_gyro_mode(t_ns);
    predict_axis(tilt_, dt, params_.angle_accel_dps2);
    predict_axis(roll_, dt, params_.angle_accel_dps2);
  }
  t_ns_ = t_ns;
  // While walking, the gait model predicts the rotations better than constant rates (the
  // gyroscope, when there is one, better still).
  bool gait_used = false;
  if (!gyro_used && params_.use_gait && e.state != GroundState::kLost) {
    if (const auto attitude = gait_.predict(t_ns)) {
      tilt_.x(0) = attitude->pitch_deg;
      roll_.x(0) = attitude->roll_deg;
      gait_used = true;
    }
  }

  bool fused = false;
  // The residual test needs a few fused fits to know the rig's noise at this size.
  constexpr int kFitsForTypicalResidual = 5;
  const bool straddle = params_.max_residual_ratio > 0.0 && fit.found &&
                        fused_fits_ >= kFitsForTypicalResidual &&
                        fit.rms_residual_m > params_.max_residual_ratio * typical_rms_m_;
  if (straddle) {
    e.rejection = GroundRejection::kStraddle;
  } else if (fit.found && !continues_near_floor(fit)) {
    e.rejection = GroundRejection::kNearFloor;
  } else if (fit.found && e.state != GroundState::kLost) {
    // Against what the rig is known to have done since the last fused fit. (Lost, the pose
    // is the configured mount, a guess: the fitter's limits hold the fit to it.)
    double tolerance = params_.attitude_tolerance_deg;
    if (!gyro_used && !gait_used) {
      tolerance += params_.attitude_rate_dps * static_cast<double>(t_ns - last_fused_ns_) * 1e-9;
    }
    if (params_.attitude_tolerance_deg > 0.0 &&
        (std::abs(fit.mount.tilt_deg - tilt_.x(0)) > tolerance ||
         std::abs(fit.mount.roll_deg - roll_.x(0)) > tolerance)) {
      e.rejection = GroundRejection::kAttitude;
    }
  }
  if (fit.found && e.rejection == GroundRejection::kNone) {
    const Mount& m = fit.mount;
    const double s = params_.gate_sigma;
    const auto height_ok = [&] {
      return gate(height_, m.camera_height_m, params_.height_noise_m, s);
    };
    const auto angles_ok = [&] {
      return gate(tilt_, m.tilt_deg, params_.angle_noise_deg, s) &&
             gate(roll_, m.roll_deg, params_.angle_noise_deg, s);
    };
    bool accept = height_ok() && angles_ok();
    if (!accept && gyro_mode_ && height_ok() && ++angle_refusals_ >= kRefusalsToReopen) {
      // Fits that keep disagreeing with the gyroscope's angles at a sound height are the
      // floor's own slope changing (onto a ramp), which no gyroscope sees: reopen the
      // angles to them rather than hold a wrong tilt until the ground is lost. (Never
      // beyond attitude_tolerance_deg of the gyroscope's, tested above: a plane through the
      // level below, tilted to pass the height test, is refused however often it comes.)
      for (Axis* axis : {&tilt_, &roll_}) {
        axis->p(0, 0) += kReopenSigmaDeg * kReopenSigmaDeg;
      }
      accept = angles_ok();
    }
    if (accept) {
      angle_refusals_ = 0;
      correct(height_, m.camera_height_m, params_.height_noise_m);
      correct(tilt_, m.tilt_deg, params_.angle_noise_deg);
      correct(roll_, m.roll_deg, params_.angle_noise_deg);
      gait_.add(t_ns, {m.tilt_deg, m.roll_deg});
      last_fused_ns_ = t_ns;
      fused = true;
      // A running mean over about the last 20 fused fits.
      ++fused_fits_;
      const double weight = std::max(0.05, 1.0 / fused_fits_);
      typical_rms_m_ += weight * (fit.rms_residual_m - typical_rms_m_);
    } else {
      e.rejection = GroundRejection::kJump;
    }
  }
  e.fit_rejected = e.rejection != GroundRejection::kNone;
  if (!fused) {
    // No evidence this frame: hold the last estimate rather than extrapolate rates that a
    // few noisy fits next to an edge can make large (the uncertainty still grows). While
    // walking, the gait model's tilt and roll stand instead, and the gyroscope's rather
    // than either where it measured the interval.
    const bool gait = params_.use_gait && gait_.predict(t_ns).has_value();
    height_.x(0) = held[0];
    if (!gait && !gyro_used) {
      tilt_.x(0) = held[1];
      roll_.x(0) = held[2];
    }
  }
  const GroundState before = e.state;
  if (fused) {
    e.state = GroundState::kTracked;
  } else if (static_cast<double>(t_ns - last_fused_ns_) * 1e-9 > params_.lost_after_s) {
    if (before != GroundState::kLost) {
      // Long enough without ground for the motion model to have drifted: start again
      // from the mount, wide open for the next fit.
      reset(t_ns);
      gait_.reset();
    } else {
      e.lost_s += dt;
    }
    e.state = GroundState::kLost;
  } else {
    e.state = GroundState::kPredicted;
  }
  e.gait = gait_.state();
  e.gyro = gyro_used;
  e.tilt_bias_dps = gyro_mode_ ? tilt_.x(1) : bias_dps_[0];
  e.roll_bias_dps = gyro_mode_ ? roll_.x(1) : bias_dps_[1];
  e.mount = e.state == GroundState::kLost ? configured_ : mount_of(height_, tilt_, roll_);
  return e;
}

}  // namespace stepguard
