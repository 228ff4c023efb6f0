#include "pipeline/ground/ground_plane_fitter.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace stepguard {

namespace {

// Three points whose (u, v) triangle is smaller than this (px^2) fix no plane.
constexpr double kMinSampleArea = 4.0;

bool plane_through(const DisparityPoint& p, const DisparityPoint& q, const DisparityPoint& r,
                   DisparityPlane& plane) {
  const double qu = double{q.u} - double{p.u}, qv = double{q.v} - double{p.v},
               qd = double{q.d} - double{p.d};
  const double ru = double{r.u} - double{p.u}, rv = double{r.v} - double{p.v},
               rd = double{r.d} - double{p.d};
  const double det = qu * rv - qv * ru;  // twice the triangle's area
  if (std::abs(det) < 2.0 * kMinSampleArea) {
    return false;
  }
  plane.a = (qd * rv - qv * rd) / det;
  plane.b = (qu * rd - qd * ru) / det;
  plane.c = double{p.d} - plane.a * double{p.u} - plane.b * double{p.v};
  return true;
}

}  // namespace

std::string_view to_string(GroundFitRefusal refusal) {
  switch (refusal) {
    case GroundFitRefusal::kNone:
      return "none";
    case GroundFitRefusal::kTooFewPoints:
      return "too few points";
    case GroundFitRefusal::kThinSupport:
      return "thin support";
    case GroundFitRefusal::kNotAFloor:
      return "not a floor";
  }
  return "?";
}

int ransac_sample_count(double contamination, int sample_size, double confidence) {
  const double good = std::pow(1.0 - contamination, sample_size);
  if (good >= 1.0) {
    return 1;
  }
  if (good <= 0.0) {
    return 1 << 20;
  }
  return static_cast<int>(std::ceil(std::log(1.0 - confidence) / std::log(1.0 - good)));
}

GroundPlaneFitter::GroundPlaneFitter(const GroundFitParams& params,
                                     const RectifiedGeometry& geometry, const Mount& configured)
    : params_(params),
      geometry_(geometry),
      configured_(configured),
      relative_tolerance_(params.inlier_tolerance_m / configured.camera_height_m) {
  // The grid below never yields more than max_points plus one row and one column.
  const auto capacity = static_cast<std::size_t>(params.max_points) +
                        static_cast<std::size_t>(geometry.size.width + geometry.size.height) + 1;
  points_.resize(capacity);
  inlier_.resize(capacity);
}

const GroundFit& GroundPlaneFitter::fit(const cv::Mat& disparity16, const cv::Rect& roi,
                                        int min_valid_disparity16, const Mount& predicted) {
  CV_Assert(disparity16.type() == CV_16SC1 && disparity16.size() == geometry_.size);
  const cv::Rect area = roi & cv::Rect(cv::Point(0, 0), geometry_.size);
  // Where ground is expected: from the bottom of the view up to region_distance_m.
  const double top = row_for_floor_distance(params_.region_distance_m, geometry_, predicted);
  const int first_row = std::clamp(static_cast<int>(std::ceil(top)), area.y, area.y + area.height);
  const int rows = area.y + area.height - first_row;
  count_ = 0;
  if (rows > 0 && area.width > 0) {
    const double cells = static_cast<double>(rows) * area.width;
    const int step = std::max(
        1, static_cast<int>(std::ceil(std::sqrt(cells / std::max(1, params_.max_points)))));
    const int min_d16 = std::max(1, min_valid_disparity16);
    for (int v = first_row + step / 2; v < area.y + area.height && count_ < points_.size();
         v += step) {
      const short* row = disparity16.ptr<short>(v);
      for (int u = area.x + step / 2; u < area.x + area.width && count_ < points_.size();
           u += step) {
        if (row[u] >= min_d16) {
          points_[count_++] = {static_cast<float>(u), static_cast<float>(v), row[u] / 16.0F};
        }
      }
    }
  }
  return fit_points({points_.data(), count_});
}

int GroundPlaneFitter::count_inliers(const DisparityPlane& plane,
                                     std::span<const DisparityPoint> points, bool mark) {
  int inliers = 0;
  const auto a = static_cast<float>(plane.a), b = static_cast<float>(plane.b),
             c = static_cast<float>(plane.c);
  const auto tolerance = static_cast<float>(relative_tolerance_);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const DisparityPoint& p = points[i];
    const float expected = a * p.u + b * p.v + c;
    const bool in = expected > 0.0F && std::abs(p.d - expected) <= tolerance * expected;
    inliers += in;
    if (mark) {
      inlier_[i] = in;
    }
  }
  return inliers;
}

bool GroundPlaneFitter::refit(std::span<const DisparityPoint> points, DisparityPlane& plane) const {
  // Least squares for (a, b, c) over the inliers: the normal equations of [u v 1] x = d,
  // centred on the mean pixel so that they stay well conditioned in float-sized sums.
  double mu = 0.0, mv = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (inlier_[i]) {
      mu += double{points[i].u}, mv += double{points[i].v}, ++n;
    }
  }
  if (n < 3) {
    return false;
  }
  mu /= n, mv /= n;
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (inlier_[i]) {
      const Eigen::Vector3d x(double{points[i].u} - mu, double{points[i].v} - mv, 1.0);
      normal += x * x.transpose();
      rhs += x * double{points[i].d};
    }
  }
  const Eigen::LDLT<Eigen::Matrix3d> solver(normal);
  if (solver.info() != Eigen::Success || !solver.isPositive()) {
    return false;
  }
  const Eigen::Vector3d x = solver.solve(rhs);
  if (!x.allFinite()) {
    return false;
  }
  plane.a = x(0);
  plane.b = x(1);
  plane.c = x(2) - x(0) * mu - x(1) * mv;
  return true;
}

const GroundFit& GroundPlaneFitter::fit_points(std::span<const DisparityPoint> points) {
  GroundFit& fit = fit_;
  fit = GroundFit{};
  fit.points = static_cast<int>(points.size());
  if (fit.points < std::max(3, params_.min_points)) {
    fit.refusal = GroundFitRefusal::kTooFewPoints;
    return fit;
  }
  // Eq. 3 fixes the worst-case sample count; as better planes turn up the count needed
  // for their observed inlier share falls, and sampling stops there (adaptive RANSAC).
  int needed = ransac_sample_count(params_.contamination, 3, params_.confidence);
  std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
  DisparityPlane best;
  int best_inliers = 0;
  for (int k = 0; k < needed; ++k) {
    ++fit.samples;
    DisparityPlane candidate;
    if (!plane_through(points[pick(random_)], points[pick(random_)], points[pick(random_)],
                       candidate)) {
      continue;
    }
    const int inliers = count_inliers(candidate, points, false);
    if (inliers > best_inliers) {
      best_inliers = inliers;
      best = candidate;
      const double share = static_cast<double>(inliers) / fit.points;
      needed = std::min(needed, ransac_sample_count(1.0 - share, 3, params_.confidence));
    }
  }
  if (best_inliers < 3) {
    fit.refusal = GroundFitRefusal::kThinSupport;
    return fit;
  }
  // Least squares on the inliers, twice: the refitted plane may gather a few more.
  DisparityPlane plane = best;
  int inliers = count_inliers(plane, points, true);
  for (int pass = 0; pass < 2; ++pass) {
    DisparityPlane refined;
    if (!refit(points, refined)) {
      break;
    }
    const int refined_inliers = count_inliers(refined, points, false);
    if (refined_inliers < inliers) {
      break;
    }
    plane = refined;
    inliers = count_inliers(plane, points, true);
  }
  fit.plane = plane;
  fit.inliers = inliers;
  fit.inlier_share = static_cast<double>(inliers) / fit.points;
  double squares = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (inlier_[i]) {
      // Height of the point over the plane's floor: h (1 - d_plane / d), near h (d - d_p) / d.
      const double d = points[i].d;
      const double expected = plane.at(points[i].u, points[i].v);
      const double r = configured_.camera_height_m * (d - expected) / d;
      squares += r * r;
    }
  }
  fit.rms_residual_m = inliers ? std::sqrt(squares / inliers) : 0.0;
  if (fit.inlier_share < params_.min_inlier_share) {
    fit.refusal = GroundFitRefusal::kThinSupport;
    return fit;
  }
  const std::optional<Mount> mount = mount_from_disparity_plane(plane, geometry_);
  if (!mount ||
      std::abs(mount->camera_height_m - configured_.camera_height_m) >
          params_.max_height_change_m ||
      std::abs(mount->tilt_deg - configured_.tilt_deg) > params_.max_tilt_change_deg ||
      std::abs(mount->roll_deg - configured_.roll_deg) > params_.max_roll_change_deg) {
    fit.refusal = GroundFitRefusal::kNotAFloor;
    if (mount) {
      fit.mount = *mount;
    }
    return fit;
  }
  fit.mount = *mount;
  fit.found = true;
  fit.refusal = GroundFitRefusal::kNone;
  return fit;
}

}  // namespace stepguard
