#include "pipeline/health/calibration_monitor.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace stepguard {

namespace {

// Huber's constant for 95 % efficiency on Gaussian noise.
constexpr double kHuber = 1.345;
// A misalignment this small is left alone: below what the check resolves in a window.
constexpr double kNegligiblePx = 0.1;
// A kNeedsCheck clears only once every figure is back below this share of its limit.
constexpr double kClearShare = 0.8;
// Floor bias: each look's medians are averaged over about this many looks.
constexpr int kFloorLooks = 10;
// ... from at least this many floor pixels per fifth.
constexpr int kFloorMinPixels = 100;
// A look whose textured points matched less than this share, of at least this many, found
// the rows beyond the search's reach ...
constexpr double kMinMatchedShare = 0.25;
constexpr int kMinTexturedPoints = 24;
// ... and this many such looks in a row are a rig to be checked.
constexpr int kBlindLooks = 3;

}  // namespace

std::string_view to_string(CalibrationState state) {
  switch (state) {
    case CalibrationState::kUnchecked:
      return "unchecked";
    case CalibrationState::kGood:
      return "good";
    case CalibrationState::kCorrected:
      return "corrected";
    case CalibrationState::kNeedsCheck:
      return "check-needed";
  }
  return "unchecked";
}

CalibrationMonitor::CalibrationMonitor(const CalibrationCheckParams& params,
                                       const RowAlignmentParams& alignment,
                                       const RectifiedGeometry& geometry, cv::Size camera_size,
                                       double tolerance_px)
    : params_(params),
      geometry_(geometry),
      camera_size_(camera_size),
      sx_(static_cast<double>(geometry.size.width) / camera_size.width),
      sy_(static_cast<double>(geometry.size.height) / camera_size.height),
      cx_((geometry.cx_px + 0.5) / sx_ - 0.5),
      cy_((geometry.cy_px + 0.5) / sy_ - 0.5),
      alignment_(alignment) {
  const std::size_t per_check =
      static_cast<std::size_t>(alignment_.params().grid_cols * alignment_.params().grid_rows);
  const double interval_s = std::max(params_.interval_s, 0.01);
  const auto checks = static_cast<std::size_t>(std::ceil(params_.window_s / interval_s)) +
                      static_cast<std::size_t>(std::max(0, params_.warmup_frames)) + 2;
  ring_.resize(per_check * std::min<std::size_t>(checks, 400));
  weights_.resize(ring_.size());
  residuals_.resize(ring_.size());
  health_.tolerance_px = tolerance_px / sx_;
}

bool CalibrationMonitor::due(std::int64_t t_ns) const {
  if (!params_.enabled) {
    return false;
  }
  if (health_.checks < static_cast<std::uint32_t>(std::max(0, params_.warmup_frames))) {
    return true;
  }
  return static_cast<double>(t_ns - last_check_ns_) >= params_.interval_s * 1e9;
}

const CalibrationHealth& CalibrationMonitor::check(std::int64_t t_ns, const cv::Mat& left,
                                                   const cv::Mat& right, const cv::Mat& disparity16,
                                                   const cv::Rect& roi, int min_d16,
                                                   const DisparityPlane* floor,
                                                   const RowOffsetModel& applied) {
  last_check_ns_ = t_ns;
  ++health_.checks;
  health_.t_ns = t_ns;
  cv::Vec3d plane;
  if (floor != nullptr) {
    plane = cv::Vec3d(floor->a, floor->b, floor->c);
  }
  // Once the fit holds, the search looks only about the offset it predicts for these views
  // (the measured misalignment less the correction in force), in the working pixels.
  cv::Vec3d expected;
  const bool narrow =
      (health_.state == CalibrationState::kGood || health_.state == CalibrationState::kCorrected) &&
      health_.residual_px < 0.5;
  if (narrow) {
    const RowOffsetModel& m = health_.measured;
    const double t = m.shift_px - applied.shift_px;
    const double r = m.rotation - applied.rotation;
    const double s = m.scale - applied.scale;
    expected = cv::Vec3d(sy_ * r / sx_, s,
                         sy_ * (t + r * (0.5 / sx_ - 0.5 - cx_) + s * (0.5 / sy_ - 0.5 - cy_)));
  }
  const std::vector<RowOffsetSample>* found =
      &alignment_.measure(left, right, disparity16, roi, min_d16, floor ? &plane : nullptr,
                          narrow ? &expected : nullptr);
  // The rows moved since the fit (a knock): the narrow search finds few of its points. Look
  // again on the same views with the whole reach.
  const auto too_few = [&] {
    return alignment_.textured_points() >= kMinTexturedPoints &&
           static_cast<double>(found->size()) < kMinMatchedShare * alignment_.textured_points();
  };
  if (narrow && too_few()) {
    found = &alignment_.measure(left, right, disparity16, roi, min_d16, floor ? &plane : nullptr,
                                nullptr);
  }
  // Texture everywhere, and still almost nothing matched: the rows are beyond the search's
  // reach. A rig it cannot measure is not one it can vouch for.
  blind_looks_ = too_few() ? blind_looks_ + 1 : 0;
  const auto& samples = *found;
  for (const RowOffsetSample& s : samples) {
    // To the calibration's pixels, and back to the calibration's own misalignment.
    const double du = (static_cast<double>(s.u_px) + 0.5) / sx_ - 0.5 - cx_;
    const double dv = (static_cast<double>(s.v_px) + 0.5) / sy_ - 0.5 - cy_;
    const double dy = static_cast<double>(s.dy_px) / sy_ + applied.at(du, dv);
    ring_[head_] = {t_ns, du, dv, dy};
    head_ = (head_ + 1) % ring_.size();
    size_ = std::min(size_ + 1, ring_.size());
  }
  if (floor != nullptr) {
    // The floor plane here is the tracker's prediction, a frame or more old on a threaded
    // runtime: a pitch or roll it has not caught up with moves every column's median alike,
    // or along the row in a line, and the tracker absorbs both. What no plane explains is the
    // rig's: the columns' bend about the line through them.
    const FloorBiasColumns& columns = floor_meter_.measure(disparity16, roi, min_d16, *floor);
    bool all_columns = true;
    for (const int pixels : columns.pixels) {
      all_columns = all_columns && pixels >= kFloorMinPixels;
    }
    if (all_columns) {
      constexpr int kColumns = FloorBiasColumns::kColumns;
      double mean = 0.0, slope = 0.0, spread = 0.0;
      for (int c = 0; c < kColumns; ++c) {
        mean += columns.median_px[static_cast<std::size_t>(c)] / kColumns;
      }
      for (int c = 0; c < kColumns; ++c) {
        const double x = c - 0.5 * (kColumns - 1);
        slope += x * columns.median_px[static_cast<std::size_t>(c)];
        spread += x * x;
      }
      slope /= spread;
      const int looks = std::min(floor_looks_[0] + 1, kFloorLooks);
      for (int c = 0; c < kColumns; ++c) {
        const auto i = static_cast<std::size_t>(c);
        const double bend = columns.median_px[i] - (mean + slope * (c - 0.5 * (kColumns - 1)));
        floor_mean_px_[i] += (bend - floor_mean_px_[i]) / looks;
        floor_looks_[i] = looks;
      }
    }
    double worst = -1.0;
    bool all_seen = true;
    for (std::size_t c = 0; c < floor_mean_px_.size(); ++c) {
      all_seen = all_seen && floor_looks_[c] >= kFloorLooks / 2;
      worst = std::max(worst, std::abs(floor_mean_px_[c]) / sx_);
    }
    health_.floor_bias_px = all_seen ? worst : -1.0;
  }
  fit(t_ns);
  decide();
  return health_;
}

void CalibrationMonitor::fit(std::int64_t t_ns) {
  // The window's samples, newest first, until one is older than window_s.
  std::size_t n = 0;
  const auto oldest_ns = t_ns - static_cast<std::int64_t>(params_.window_s * 1e9);
  for (; n < size_; ++n) {
    const Sample& s = ring_[(head_ + ring_.size() - 1 - n) % ring_.size()];
    if (s.t_ns < oldest_ns) {
      break;
    }
  }
  health_.samples = static_cast<int>(n);
  if (n < 3) {
    return;
  }
  const auto at = [&](std::size_t i) -> const Sample& {
    return ring_[(head_ + ring_.size() - 1 - i) % ring_.size()];
  };
  // Iteratively reweighted least squares with Huber's weights: a patch matched on the wrong
  // structure (a repeated texture, an occlusion) does not pull the model.
  std::fill_n(weights_.begin(), n, 1.0);
  Eigen::Vector3d model = Eigen::Vector3d::Zero();
  double sigma = 0.0;
  for (int iteration = 0; iteration < 5; ++iteration) {
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      const Sample& s = at(i);
      const Eigen::Vector3d x(1.0, s.du_px, s.dv_px);
      normal += weights_[i] * x * x.transpose();
      rhs += weights_[i] * s.dy_px * x;
    }
    // A ridge on the slopes keeps a narrow spread of points from inventing a rotation.
    normal(1, 1) += 1e-3;
    normal(2, 2) += 1e-3;
    model = normal.ldlt().solve(rhs);
    for (std::size_t i = 0; i < n; ++i) {
      const Sample& s = at(i);
      residuals_[i] = std::abs(s.dy_px - (model[0] + model[1] * s.du_px + model[2] * s.dv_px));
    }
    // The residuals' scale, from their median absolute value.
    const auto mid = residuals_.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(residuals_.begin(), mid, residuals_.begin() + static_cast<std::ptrdiff_t>(n));
    sigma = std::max(1.4826 * *mid, 0.02);
    for (std::size_t i = 0; i < n; ++i) {
      const Sample& s = at(i);
      const double r = std::abs(s.dy_px - (model[0] + model[1] * s.du_px + model[2] * s.dv_px));
      weights_[i] = r <= kHuber * sigma ? 1.0 : kHuber * sigma / r;
    }
  }
  health_.measured = {model[0], model[1], model[2]};
  health_.residual_px = sigma;
  health_.max_offset_px = health_.measured.max_abs_px(camera_size_);
  health_.scale_bias_px = std::abs(model[2]) * 0.5 * camera_size_.width;
}

void CalibrationMonitor::decide() {
  health_.warming_up = health_.checks < static_cast<std::uint32_t>(params_.warmup_frames);
  health_.unmatched = blind_looks_ >= kBlindLooks;
  if (health_.unmatched) {
    health_.state = CalibrationState::kNeedsCheck;
    return;  // textured views whose rows cannot be found: out of line beyond the search
  }
  if (health_.samples < params_.min_samples) {
    // Too little to say. A rig already told to be checked stays so: fewer samples are no
    // evidence that it was put right.
    if (health_.state != CalibrationState::kNeedsCheck) {
      health_.state = CalibrationState::kUnchecked;
    }
    return;
  }
  const double tolerance = health_.tolerance_px;
  const bool was_needed = health_.state == CalibrationState::kNeedsCheck;
  const double share = was_needed ? kClearShare : 1.0;
  const double offset_limit = params_.correct ? params_.max_correction_px : tolerance;
  const bool needed = health_.max_offset_px > share * offset_limit ||
                      health_.scale_bias_px > share * tolerance ||
                      (health_.floor_bias_px >= 0.0 &&
                       health_.floor_bias_px > share * params_.floor_bias_share * tolerance);
  if (needed) {
    health_.state = CalibrationState::kNeedsCheck;
    return;  // the correction in force stays: a worse one would not help
  }
  if (params_.correct && health_.max_offset_px > kNegligiblePx) {
    health_.correction = health_.measured;
    health_.state = CalibrationState::kCorrected;
  } else {
    health_.correction = RowOffsetModel{};
    health_.state = CalibrationState::kGood;
  }
}

}  // namespace stepguard
