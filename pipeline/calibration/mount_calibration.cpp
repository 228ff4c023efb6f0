#include "pipeline/calibration/mount_calibration.h"

#include <algorithm>
#include <cmath>

namespace stepguard {

namespace {

double median_of(std::vector<double> values) {
  const auto middle = values.begin() + static_cast<long>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// Median and robust standard deviation (1.4826 x MAD: the standard deviation of a normal
// distribution with that MAD) of one axis, never below `floor`.
struct Spread {
  double median = 0.0;
  double sigma = 0.0;
};

Spread robust_spread(const std::vector<double>& values, double floor) {
  Spread s;
  s.median = median_of(values);
  std::vector<double> deviations;
  deviations.reserve(values.size());
  for (double v : values) {
    deviations.push_back(std::abs(v - s.median));
  }
  s.sigma = std::max(1.4826 * median_of(deviations), floor);
  return s;
}

double stddev(const std::vector<double>& values, double mean) {
  if (values.size() < 2) {
    return 0.0;
  }
  double squares = 0.0;
  for (double v : values) {
    squares += (v - mean) * (v - mean);
  }
  return std::sqrt(squares / static_cast<double>(values.size() - 1));
}

GroundFitParams widened(GroundFitParams fit, const MountCalibrationParams& params) {
  fit.max_height_change_m = params.max_height_change_m;
  fit.max_tilt_change_deg = params.max_tilt_change_deg;
  fit.max_roll_change_deg = params.max_roll_change_deg;
  return fit;
}

}  // namespace

MountCalibration average_mount_fits(std::span<const GroundFit> fits,
                                    const MountCalibrationParams& params) {
  MountCalibration result;
  result.frames = static_cast<int>(fits.size());
  std::vector<double> height, tilt, roll;
  std::vector<const GroundFit*> found;
  for (const GroundFit& fit : fits) {
    if (!fit.found) {
      ++result.refusals.at(static_cast<std::size_t>(fit.refusal));
      continue;
    }
    found.push_back(&fit);
    height.push_back(fit.mount.camera_height_m);
    tilt.push_back(fit.mount.tilt_deg);
    roll.push_back(fit.mount.roll_deg);
  }
  result.fits = static_cast<int>(found.size());
  if (found.empty()) {
    return result;
  }
  const Spread h = robust_spread(height, params.min_sigma_height_m);
  const Spread t = robust_spread(tilt, params.min_sigma_angle_deg);
  const Spread r = robust_spread(roll, params.min_sigma_angle_deg);
  const auto outside = [&](double v, const Spread& s) {
    return params.outlier_sigmas > 0.0 && std::abs(v - s.median) > params.outlier_sigmas * s.sigma;
  };
  std::vector<double> kept_h, kept_t, kept_r;
  for (std::size_t i = 0; i < found.size(); ++i) {
    if (outside(height[i], h) || outside(tilt[i], t) || outside(roll[i], r)) {
      ++result.outliers;
      continue;
    }
    kept_h.push_back(height[i]);
    kept_t.push_back(tilt[i]);
    kept_r.push_back(roll[i]);
    result.mean_inlier_share += found[i]->inlier_share;
    result.mean_rms_residual_m += found[i]->rms_residual_m;
  }
  result.kept = static_cast<int>(kept_h.size());
  if (result.kept == 0) {
    return result;
  }
  const auto mean = [](const std::vector<double>& v) {
    double sum = 0.0;
    for (double x : v) {
      sum += x;
    }
    return sum / static_cast<double>(v.size());
  };
  result.mean = {mean(kept_h), mean(kept_t), mean(kept_r)};
  result.stddev = {stddev(kept_h, result.mean.camera_height_m),
                   stddev(kept_t, result.mean.tilt_deg), stddev(kept_r, result.mean.roll_deg)};
  result.mean_inlier_share /= result.kept;
  result.mean_rms_residual_m /= result.kept;
  return result;
}

MountCalibrator::MountCalibrator(const GroundFitParams& fit, const RectifiedGeometry& geometry,
                                 const Mount& configured, const MountCalibrationParams& params)
    : params_(params),
      fitter_(std::make_unique<GroundPlaneFitter>(widened(fit, params), geometry, configured)),
      predicted_(configured) {}

const GroundFit& MountCalibrator::add(const cv::Mat& disparity16, const cv::Rect& roi,
                                      int min_valid_disparity16) {
  const GroundFit& fit = fitter_->fit(disparity16, roi, min_valid_disparity16, predicted_);
  fits_.push_back(fit);
  if (fit.found) {
    // The region where the floor is expected follows what the frames show, so a poor
    // first guess costs the first frame at most.
    ++found_;
    sum_.camera_height_m += fit.mount.camera_height_m;
    sum_.tilt_deg += fit.mount.tilt_deg;
    sum_.roll_deg += fit.mount.roll_deg;
    predicted_ = {sum_.camera_height_m / found_, sum_.tilt_deg / found_, sum_.roll_deg / found_};
  }
  return fit;
}

}  // namespace stepguard
