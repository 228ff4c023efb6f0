#include "pipeline/ground_tracker.h"

#include <algorithm>
#include <cmath>

#include "pipeline/ground_geometry.h"

namespace stepguard {

namespace {

// The uncertainty of a fresh (or reset) estimate: the configured mount is a guess good to
// some centimetres and degrees, and its rates are unknown.
constexpr double kInitialHeightSigmaM = 0.05, kInitialHeightRateSigma = 0.3;
constexpr double kInitialAngleSigmaDeg = 8.0, kInitialAngleRateSigma = 40.0;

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

GroundTracker::GroundTracker(const GroundTrackerParams& params, const GaitParams& gait,
                             const Mount& configured)
    : params_(params), configured_(configured), gait_(gait) {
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
    leave_gyro_mode();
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
    enter_gyro_mode();
  }
}

void GroundTracker::enter_gyro_mode() {
  if (gyro_mode_) {
    return;
  }
  Axis* axes[2] = {&tilt_, &roll_};
  for (int i = 0; i < 2; ++i) {
    axes[i]->x(1) = bias_dps_[i];
    axes[i]->p(0, 1) = axes[i]->p(1, 0) = 0.0;
    axes[i]->p(1, 1) = bias_var_[i];
  }
  gyro_mode_ = true;
}

void GroundTracker::leave_gyro_mode() {
  if (!gyro_mode_) {
    return;
  }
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

bool GroundTracker::gyro_usable(const GyroInterval& gyro, double dt_s) const {
  // An interval covering less than half the time since the last frame (the IMU stalled,
  // or frames were dropped with their samples) says too little about it.
  return params_.use_gyro && gyro.samples >= 2 && dt_s > 0.0 && gyro.span_s() >= 0.5 * dt_s;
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
  const double rate_error = params_.gyro_noise_dps * dt_s;
  const double drift = params_.gyro_bias_drift_dps;
  axis.p = f * axis.p * f.transpose();
  axis.p(0, 0) += rate_error * rate_error;
  axis.p(1, 1) += drift * drift * dt_s;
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
  if (gyro_usable(gyro, dt)) {
    const AttitudeRates rates =
        attitude_rates(mount_of(height_, tilt_, roll_), gyro.mean_rate_rad_s());
    // In gyro mode the second state is the bias; otherwise no bias is known beyond the kept one.
    const double bias[2] = {gyro_mode_ ? tilt.x(1) : bias_dps_[0],
                            gyro_mode_ ? roll.x(1) : bias_dps_[1]};
    tilt.x(0) += (rates.tilt_dps - bias[0]) * dt;
    roll.x(0) += (rates.roll_dps - bias[1]) * dt;
    return mount_of(height, tilt, roll);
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
  const bool gyro_used = gyro_usable(gyro, dt);
  if (gyro_used) {
    // The rates at the pose the interval started from (they change little within it).
    const AttitudeRates rates =
        attitude_rates(mount_of(height_, tilt_, roll_), gyro.mean_rate_rad_s());
    enter_gyro_mode();
    predict_with_gyro(tilt_, rates.tilt_dps, dt);
    predict_with_gyro(roll_, rates.roll_dps, dt);
    gyro_rate_dps_[0] = rates.tilt_dps - tilt_.x(1);
    gyro_rate_dps_[1] = rates.roll_dps - roll_.x(1);
  } else {
    leave_gyro_mode();
    predict_axis(tilt_, dt, params_.angle_accel_dps2);
    predict_axis(roll_, dt, params_.angle_accel_dps2);
  }
  t_ns_ = t_ns;
  // While walking, the gait model predicts the rotations better than constant rates (the
  // gyroscope, when there is one, better still).
  if (!gyro_used && params_.use_gait && e.state != GroundState::kLost) {
    if (const auto attitude = gait_.predict(t_ns)) {
      tilt_.x(0) = attitude->pitch_deg;
      roll_.x(0) = attitude->roll_deg;
    }
  }

  bool fused = false;
  // The residual test needs a few fused fits to know the rig's noise at this size.
  constexpr int kFitsForTypicalResidual = 5;
  const bool straddle = params_.max_residual_ratio > 0.0 && fit.found &&
                        fused_fits_ >= kFitsForTypicalResidual &&
                        fit.rms_residual_m > params_.max_residual_ratio * typical_rms_m_;
  if (fit.found && !straddle) {
    const Mount& m = fit.mount;
    const double s = params_.gate_sigma;
    if (gate(height_, m.camera_height_m, params_.height_noise_m, s) &&
        gate(tilt_, m.tilt_deg, params_.angle_noise_deg, s) &&
        gate(roll_, m.roll_deg, params_.angle_noise_deg, s)) {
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
      e.fit_rejected = true;
    }
  } else if (straddle) {
    e.fit_rejected = true;
  }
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
