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

// Least squares of d = a (u - mu) + b (v - mv) + c over chosen points, centred on their mean
// pixel (as GroundPlaneFitter::refit()), with what the coefficients' covariance needs.
struct PlaneLeastSquares {
  double mu = 0.0, mv = 0.0;
  int n = 0;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();        // (a, b, c at the mean pixel)
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();      // sum of [u-mu v-mv 1]^T d
  Eigen::Matrix3d inverse = Eigen::Matrix3d::Zero();  // of the normal matrix
  double squares = 0.0;                               // sum of d^2

  DisparityPlane plane() const { return {x(0), x(1), x(2) - x(0) * mu - x(1) * mv}; }
};

// False with fewer than 4 points, or all of them in one row or column.
template <typename Take>
bool least_squares(std::span<const DisparityPoint> points, Take take, PlaneLeastSquares& out) {
  double mu = 0.0, mv = 0.0;
  int n = 0;
  for (const DisparityPoint& p : points) {
    if (take(p)) {
      mu += double{p.u}, mv += double{p.v}, ++n;
    }
  }
  if (n < 4) {
    return false;
  }
  mu /= n, mv /= n;
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double squares = 0.0;
  for (const DisparityPoint& p : points) {
    if (take(p)) {
      const Eigen::Vector3d x(double{p.u} - mu, double{p.v} - mv, 1.0);
      normal += x * x.transpose();
      rhs += x * double{p.d};
      squares += double{p.d} * double{p.d};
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
  out = {mu, mv, n, x, rhs, solver.solve(Eigen::Matrix3d::Identity()), squares};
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
  near_heights_.resize(capacity);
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
  judge(plane, points);
  return fit;
}

const GroundFit& GroundPlaneFitter::judge_plane(const DisparityPlane& plane,
                                                std::span<const DisparityPoint> points) {
  fit_ = GroundFit{};
  fit_.points = static_cast<int>(std::min(points.size(), inlier_.size()));
  judge(plane, points.first(static_cast<std::size_t>(fit_.points)));
  return fit_;
}

void GroundPlaneFitter::judge(const DisparityPlane& plane, std::span<const DisparityPoint> points) {
  GroundFit& fit = fit_;
  const int inliers = count_inliers(plane, points, true);
  fit.plane = plane;
  fit.inliers = inliers;
  fit.inlier_share = points.empty() ? 0.0 : static_cast<double>(inliers) / fit.points;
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
  if (fit.inliers < 3 || fit.inlier_share < params_.min_inlier_share) {
    fit.refusal = GroundFitRefusal::kThinSupport;
    return;
  }
  measure_near_floor(plane, points);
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
    return;
  }
  fit.mount = *mount;
  fit.found = true;
  fit.refusal = GroundFitRefusal::kNone;
}

void GroundPlaneFitter::measure_near_floor(const DisparityPlane& plane,
                                           std::span<const DisparityPoint> points) {
  // The region runs from its far row down to the bottom of the view, and the bottom rows see
  // the floor nearest the camera's foot point: the floor the user stands on, which must
  // continue into any plane taken for it. A plane through the level beyond an edge, tilted
  // so that its height at the camera passes the height check, runs centimetres below that
  // floor there (8 deg of tilt: 11 cm at 0.65 m), where the height check extrapolates to a
  // foot point no camera sees; and where the edge is so close that the nearest rows see
  // the level below themselves, the plane crosses that level at its tilt instead of lying
  // on it. So the near floor is measured twice against the plane: the median height of its
  // points above it, and its own plane's tilt and roll.
  fit_.near_points = 0;
  fit_.near_offset_m = 0.0;
  fit_.near_floor_seen = false;
  fit_.near_tilt_sigma_deg = fit_.near_roll_sigma_deg = 0.0;
  if (points.empty()) {
    return;
  }
  float top = points[0].v, bottom = points[0].v;
  for (const DisparityPoint& p : points) {
    top = std::min(top, p.v);
    bottom = std::max(bottom, p.v);
  }
  const auto from =
      static_cast<float>(double{bottom} - params_.near_floor_share * double{bottom - top});
  const auto near = [&](const DisparityPoint& p) { return p.v >= from && p.d > 0.0F; };
  // As the residual: a point's height over the plane along its ray, h (d - d_p) / d.
  const auto height = [&](const DisparityPoint& p) {
    return configured_.camera_height_m * (double{p.d} - plane.at(p.u, p.v)) / double{p.d};
  };
  std::size_t n = 0;
  for (const DisparityPoint& p : points) {
    if (near(p)) {
      near_heights_[n++] = static_cast<float>(height(p));
    }
  }
  if (n == 0) {
    return;
  }
  // The median: the level most of the near floor is on, whatever an obstacle or a few
  // mismatches there say.
  const auto middle = near_heights_.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(near_heights_.begin(), middle,
                   near_heights_.begin() + static_cast<std::ptrdiff_t>(n));
  fit_.near_points = static_cast<int>(n);
  fit_.near_offset_m = double{*middle};
  // The near floor's own plane: least squares on the points of that level (within twice the
  // inlier tolerance of the median: a step's two levels are further apart), then twice more
  // on the points within the inlier tolerance of the plane found, so that it is the near
  // floor's own and not leaning towards the plane under test (a band of heights over a
  // plane tilted across the level cuts the level's points at a slant).
  const double band = 2.0 * params_.inlier_tolerance_m;
  PlaneLeastSquares ls;
  if (!least_squares(
          points,
          [&](const DisparityPoint& p) {
            return near(p) && std::abs(height(p) - fit_.near_offset_m) <= band;
          },
          ls)) {
    return;  // too few, or all in one row: no tilt to read
  }
  for (int pass = 0; pass < 2; ++pass) {
    const DisparityPlane level = ls.plane();
    if (!least_squares(
            points,
            [&](const DisparityPoint& p) {
              const double over =
                  configured_.camera_height_m * (double{p.d} - level.at(p.u, p.v)) / double{p.d};
              return near(p) && std::abs(over) <= params_.inlier_tolerance_m;
            },
            ls)) {
      return;
    }
  }
  const Eigen::Vector3d x = ls.x;
  const double mu = ls.mu, mv = ls.mv;
  const auto pose = [&](const Eigen::Vector3d& y) {
    return mount_from_disparity_plane(DisparityPlane{y(0), y(1), y(2) - y(0) * mu - y(1) * mv},
                                      geometry_);
  };
  const std::optional<Mount> mount = pose(x);
  if (!mount) {
    return;
  }
  // How well the near rows fix that plane's tilt and roll: the least squares' covariance,
  // s^2 (N^T N)^-1 with s^2 the residuals' variance, carried to the angles through their
  // derivatives in the plane's coefficients (central differences). The nearest rows span
  // little depth: on rendered walks the tilt read there is good to 0.07 deg at 320x240 but
  // 0.4 deg at 102x76 (and the matcher's errors, correlated over its blocks, make the true
  // error about twice that), and a test of it must allow for that.
  const double variance = std::max(0.0, ls.squares - x.dot(ls.rhs)) / (ls.n - 3);
  const Eigen::Matrix3d covariance = variance * ls.inverse;
  Eigen::Vector3d tilt_gradient = Eigen::Vector3d::Zero(), roll_gradient = tilt_gradient;
  for (int i = 0; i < 3; ++i) {
    const double step = 1e-6 * (1.0 + std::abs(x(i)));
    Eigen::Vector3d up = x, down = x;
    up(i) += step;
    down(i) -= step;
    const std::optional<Mount> a = pose(up), b = pose(down);
    if (!a || !b) {
      return;
    }
    tilt_gradient(i) = (a->tilt_deg - b->tilt_deg) / (2.0 * step);
    roll_gradient(i) = (a->roll_deg - b->roll_deg) / (2.0 * step);
  }
  fit_.near_floor = *mount;
  fit_.near_tilt_sigma_deg =
      std::sqrt(std::max(0.0, tilt_gradient.dot(covariance * tilt_gradient)));
  fit_.near_roll_sigma_deg =
      std::sqrt(std::max(0.0, roll_gradient.dot(covariance * roll_gradient)));
  fit_.near_floor_seen = true;
}

}  // namespace stepguard
