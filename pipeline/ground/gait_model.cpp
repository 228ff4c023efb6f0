#include "pipeline/ground/gait_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>

namespace stepguard {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Standing still is read from the last second of motion, so it shows within a second.
constexpr double kStillWindowS = 1.0;
// How often the whole frequency band is searched (see refit()).
constexpr double kFullSearchEveryS = 0.5;

// Weighted least squares of y = D + c cos(w t) + s sin(w t), accumulated sample by sample
// as the ten weighted sums its normal equations need.
struct SinusoidFit {
  double w = 0.0, wc = 0.0, ws = 0.0, wcc = 0.0, wss = 0.0, wcs = 0.0;
  double wy = 0.0, wyc = 0.0, wys = 0.0, wyy = 0.0;

  void add(double weight, double c, double s, double y) {
    const double wc_i = weight * c, ws_i = weight * s, wy_i = weight * y;
    w += weight, wc += wc_i, ws += ws_i;
    wcc += wc_i * c, wss += ws_i * s, wcs += wc_i * s;
    wy += wy_i, wyc += wy_i * c, wys += wy_i * s, wyy += wy_i * y;
  }
  // Solves; returns the weighted residual and total sums of squares.
  bool solve(Eigen::Vector3d& coefficients, double& residual, double& total) const {
    Eigen::Matrix3d normal;
    normal << w, wc, ws, wc, wcc, wcs, ws, wcs, wss;
    const Eigen::Vector3d rhs(wy, wyc, wys);
    const Eigen::LDLT<Eigen::Matrix3d> solver(normal);
    if (w <= 0.0 || solver.info() != Eigen::Success || !solver.isPositive()) {
      return false;
    }
    coefficients = solver.solve(rhs);
    // sum w (y - x.b)^2 = sum w y^2 - b.rhs at the solution.
    residual = std::max(0.0, wyy - coefficients.dot(rhs));
    total = std::max(0.0, wyy - wy * wy / w);
    return coefficients.allFinite();
  }
};

}  // namespace

std::string_view to_string(GaitState state) {
  switch (state) {
    case GaitState::kUnknown:
      return "unknown";
    case GaitState::kStill:
      return "still";
    case GaitState::kWalking:
      return "walking";
    case GaitState::kUnsteady:
      return "unsteady";
  }
  return "?";
}

GaitModel::GaitModel(const GaitParams& params) : params_(params) {
  ring_.resize(static_cast<std::size_t>(std::ceil(params.window_s * params.max_rate_hz)) + 1);
  age_s_.resize(ring_.size());
  weight_.resize(ring_.size());
}

void GaitModel::reset() {
  head_ = size_ = 0;
  searched_ns_ = -1;
  last_fit_ns_ = 0;
  state_ = GaitState::kUnknown;
  rhythm_ = GaitRhythm{};
}

const GaitModel::Sample& GaitModel::sample(std::size_t i) const {
  return ring_[(head_ + ring_.size() - size_ + i) % ring_.size()];
}

void GaitModel::add(std::int64_t t_ns, const Attitude& attitude) {
  if (size_ > 0 && t_ns <= sample(size_ - 1).t_ns) {
    return;
  }
  ring_[head_] = {t_ns, attitude};
  head_ = (head_ + 1) % ring_.size();
  size_ = std::min(size_ + 1, ring_.size());
  // Drop what fell out of the window.
  const auto window_ns = static_cast<std::int64_t>(params_.window_s * 1e9);
  while (size_ > 1 && t_ns - sample(0).t_ns > window_ns) {
    --size_;
  }
  if (t_ns - last_fit_ns_ >= static_cast<std::int64_t>(params_.fit_interval_s * 1e9)) {
    last_fit_ns_ = t_ns;
    refit();
  }
}

double GaitModel::explained(double roll_frequency_hz, GaitRhythm* rhythm, double* pitch_phase,
                            double* roll_phase) const {
  const double w_roll = kTwoPi * roll_frequency_hz;
  SinusoidFit pitch, roll;
  for (std::size_t i = 0; i < size_; ++i) {
    const Sample& s = sample(i);
    // One sine and cosine per sample: the pitch's harmonic follows by complex powers.
    const double c1 = std::cos(w_roll * age_s_[i]), s1 = std::sin(w_roll * age_s_[i]);
    double ck = c1, sk = s1;
    for (int h = 1; h < params_.pitch_harmonic; ++h) {
      const double c = ck * c1 - sk * s1;
      sk = sk * c1 + ck * s1;
      ck = c;
    }
    pitch.add(weight_[i], ck, sk, s.attitude.pitch_deg);
    roll.add(weight_[i], c1, s1, s.attitude.roll_deg);
  }
  Eigen::Vector3d p, r;
  double p_res = 0.0, p_tot = 0.0, r_res = 0.0, r_tot = 0.0;
  if (!pitch.solve(p, p_res, p_tot) || !roll.solve(r, r_res, r_tot)) {
    return 0.0;
  }
  const double total = p_tot + r_tot;
  const double share = total > 0.0 ? 1.0 - (p_res + r_res) / total : 0.0;
  if (rhythm != nullptr) {
    rhythm->roll_frequency_hz = roll_frequency_hz;
    rhythm->pitch_offset_deg = p(0);
    rhythm->pitch_amplitude_deg = std::hypot(p(1), p(2));
    rhythm->roll_offset_deg = r(0);
    rhythm->roll_amplitude_deg = std::hypot(r(1), r(2));
    rhythm->explained_share = share;
    // y = D + c cos(w t) + s sin(w t) = D + A cos(w t - atan2(s, c)): theta(0) = -atan2(s, c).
    *pitch_phase = -std::atan2(p(2), p(1));
    *roll_phase = -std::atan2(r(2), r(1));
  }
  return share;
}

void GaitModel::refit() {
  const std::int64_t now = sample(size_ - 1).t_ns;
  const double covered_s = static_cast<double>(now - sample(0).t_ns) * 1e-9;
  // Standing still: the last second moves less than still_amplitude_deg.
  double n = 0.0, sp = 0.0, spp = 0.0, sr = 0.0, srr = 0.0;
  for (std::size_t i = size_; i-- > 0;) {
    const Sample& s = sample(i);
    if (static_cast<double>(now - s.t_ns) * 1e-9 > kStillWindowS) {
      break;
    }
    n += 1.0;
    sp += s.attitude.pitch_deg, spp += s.attitude.pitch_deg * s.attitude.pitch_deg;
    sr += s.attitude.roll_deg, srr += s.attitude.roll_deg * s.attitude.roll_deg;
  }
  if (covered_s < kStillWindowS * 0.9 || n < 4.0) {
    state_ = GaitState::kUnknown;
    return;
  }
  const double spread = std::sqrt(std::max(0.0, spp / n - (sp / n) * (sp / n)) +
                                  std::max(0.0, srr / n - (sr / n) * (sr / n)));
  if (spread < params_.still_amplitude_deg) {
    state_ = GaitState::kStill;
    return;
  }
  // A rhythm needs one and a half of the slowest strides in view.
  if (covered_s < std::min(params_.window_s * 0.95, 1.5 / params_.min_frequency_hz)) {
    state_ = GaitState::kUnknown;
    return;
  }
  // Ages and weights once per reading, for every candidate frequency.
  const double decay_s = params_.window_s / 2.0;  // the one-sided window's time constant
  for (std::size_t i = 0; i < size_; ++i) {
    age_s_[i] = static_cast<double>(sample(i).t_ns - now) * 1e-9;  // <= 0
    weight_[i] = std::exp(age_s_[i] / decay_s);
  }
  // The whole band is searched every kFullSearchEveryS; in between, the cadence changes
  // little, and only the last frequency and its neighbours are read (3 fits, not ~40).
  const double step = params_.frequency_step_hz;
  double best_f = params_.min_frequency_hz, best = -1.0;
  if (searched_ns_ < 0 || static_cast<double>(now - searched_ns_) * 1e-9 >= kFullSearchEveryS ||
      rhythm_.roll_frequency_hz <= 0.0) {
    searched_ns_ = now;
    for (double f = params_.min_frequency_hz; f <= params_.max_frequency_hz + 1e-9; f += step) {
      const double share = explained(f, nullptr, nullptr, nullptr);
      if (share > best) {
        best = share, best_f = f;
      }
    }
  } else {
    best_f = rhythm_.roll_frequency_hz;
    best = explained(best_f, nullptr, nullptr, nullptr);
  }
  // A parabola through the best grid point and its neighbours.
  const double below = explained(best_f - step, nullptr, nullptr, nullptr);
  const double above = explained(best_f + step, nullptr, nullptr, nullptr);
  const double curvature = below - 2.0 * best + above;
  if (curvature < 0.0) {
    best_f += std::clamp(0.5 * step * (below - above) / curvature, -step, step);
  }
  best_f = std::clamp(best_f, params_.min_frequency_hz, params_.max_frequency_hz);
  const double share = explained(best_f, &rhythm_, &pitch_phase_, &roll_phase_);
  fit_t_ns_ = now;
  state_ = share >= params_.min_explained_share ? GaitState::kWalking : GaitState::kUnsteady;
}

std::optional<Attitude> GaitModel::predict(std::int64_t t_ns) const {
  if (state_ != GaitState::kWalking) {
    return std::nullopt;
  }
  const double dt = static_cast<double>(t_ns - fit_t_ns_) * 1e-9;
  const double w_roll = kTwoPi * rhythm_.roll_frequency_hz;
  const double w_pitch = w_roll * params_.pitch_harmonic;
  Attitude a;
  a.pitch_deg = rhythm_.pitch_offset_deg +
                rhythm_.pitch_amplitude_deg * std::cos(pitch_phase_ + w_pitch * dt);
  a.roll_deg =
      rhythm_.roll_offset_deg + rhythm_.roll_amplitude_deg * std::cos(roll_phase_ + w_roll * dt);
  return a;
}

}  // namespace stepguard
