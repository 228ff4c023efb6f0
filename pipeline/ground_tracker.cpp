#include "pipeline/ground_tracker.h"

#include <algorithm>
#include <cmath>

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
  reset(0);
}

void GroundTracker::reset(std::int64_t t_ns) {
  const auto set = [](Axis& axis, double value, double sigma, double rate_sigma) {
    axis.x = Eigen::Vector2d(value, 0.0);
    axis.p = Eigen::Vector2d(sigma * sigma, rate_sigma * rate_sigma).asDiagonal();
  };
  set(height_, configured_.camera_height_m, kInitialHeightSigmaM, kInitialHeightRateSigma);
  set(tilt_, configured_.tilt_deg, kInitialAngleSigmaDeg, kInitialAngleRateSigma);
  set(roll_, configured_.roll_deg, kInitialAngleSigmaDeg, kInitialAngleRateSigma);
  t_ns_ = t_ns;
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

Mount GroundTracker::predict(std::int64_t t_ns) const {
  if (!params_.enabled || !started_ || estimate_.state == GroundState::kLost) {
    return configured_;
  }
  const double dt = std::max<double>(0.0, static_cast<double>(t_ns - t_ns_) * 1e-9);
  Axis height = height_, tilt = tilt_, roll = roll_;
  predict_axis(height, dt, params_.height_accel_mps2);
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

const GroundEstimate& GroundTracker::update(std::int64_t t_ns, const GroundFit& fit) {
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
  predict_axis(tilt_, dt, params_.angle_accel_dps2);
  predict_axis(roll_, dt, params_.angle_accel_dps2);
  t_ns_ = t_ns;
  // While walking, the gait model predicts the rotations better than constant rates.
  if (params_.use_gait && e.state != GroundState::kLost) {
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
    // walking, the gait model's tilt and roll stand instead.
    const bool gait = params_.use_gait && gait_.predict(t_ns).has_value();
    height_.x(0) = held[0];
    if (!gait) {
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
  e.mount = e.state == GroundState::kLost ? configured_ : mount_of(height_, tilt_, roll_);
  return e;
}

}  // namespace stepguard
