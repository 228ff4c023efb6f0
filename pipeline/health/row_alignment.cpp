#include "pipeline/health/row_alignment.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Dense>

namespace stepguard {

namespace {

// Bilinear sample of an 8-bit image; the caller keeps (x, y) at least one pixel inside.
float sample(const cv::Mat& image, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x));
  const int y0 = static_cast<int>(std::floor(y));
  const auto fx = static_cast<float>(x - x0);
  const auto fy = static_cast<float>(y - y0);
  const std::uint8_t* r0 = image.ptr<std::uint8_t>(y0) + x0;
  const std::uint8_t* r1 = image.ptr<std::uint8_t>(y0 + 1) + x0;
  const float top = static_cast<float>(r0[0]) + fx * static_cast<float>(r0[1] - r0[0]);
  const float bottom = static_cast<float>(r1[0]) + fx * static_cast<float>(r1[1] - r1[0]);
  return top + fy * (bottom - top);
}

}  // namespace

RowAlignment::RowAlignment(const RowAlignmentParams& params) : params_(params) {
  params_.half_window_px = std::max(1, params_.half_window_px);
  params_.grid_cols = std::max(1, params_.grid_cols);
  params_.grid_rows = std::max(1, params_.grid_rows);
  const int side = 2 * params_.half_window_px + 1;
  const auto n = static_cast<std::size_t>(side * side);
  template_.resize(n);
  gx_.resize(n);
  gy_.resize(n);
  right_.resize(n);
  template16_.resize(n);
  samples_.reserve(static_cast<std::size_t>(params_.grid_cols * params_.grid_rows));
}

const std::vector<RowOffsetSample>& RowAlignment::measure(const cv::Mat& left, const cv::Mat& right,
                                                          const cv::Mat& disparity16,
                                                          const cv::Rect& roi, int min_d16,
                                                          const cv::Vec3d* floor_disparity_px,
                                                          const cv::Vec3d* expected_dy_px) {
  samples_.clear();
  textured_ = 0;
  if (left.empty() || left.type() != CV_8UC1 || right.size() != left.size() ||
      right.type() != CV_8UC1) {
    return samples_;
  }
  const bool have_disparity = disparity16.size() == left.size() && disparity16.type() == CV_16S;
  const cv::Rect area = roi & cv::Rect(cv::Point(0, 0), left.size());
  const int h = params_.half_window_px;
  const int margin_v = h + params_.search_rows_px + 2;
  const int margin_u = h + params_.search_cols_px + 2;
  const int top = std::max(area.y, margin_v);
  const int bottom = std::min(area.y + area.height, left.rows - margin_v);
  const int first = std::max(area.x, margin_u);
  const int last = std::min(area.x + area.width, left.cols - margin_u);
  if (bottom <= top || last <= first) {
    return samples_;
  }
  const auto measure_grid = [&](double min_gradient) {
    samples_.clear();
    textured_ = 0;
    for (int gr = 0; gr < params_.grid_rows; ++gr) {
      const int v0 = top + static_cast<int>((gr + 0.5) * (bottom - top) / params_.grid_rows);
      for (int gc = 0; gc < params_.grid_cols; ++gc) {
        const int u0 = first + static_cast<int>((gc + 0.5) * (last - first) / params_.grid_cols);
        double d0 = -1.0;
        if (have_disparity) {
          const std::int16_t d16 = disparity16.at<std::int16_t>(v0, u0);
          if (d16 >= min_d16 && d16 > 0) {
            d0 = d16 / 16.0;
          }
        }
        if (d0 < 0.0 && floor_disparity_px != nullptr) {
          const cv::Vec3d& plane = *floor_disparity_px;
          const double d = plane[0] * u0 + plane[1] * v0 + plane[2];
          d0 = d > 0.0 ? d : -1.0;
        }
        // The right patch, with its search, must lie inside the right view.
        if (d0 < 0.0 || u0 - d0 < margin_u) {
          continue;
        }
        float dy = 0.0F;
        double expected = 0.0;
        if (expected_dy_px != nullptr) {
          const cv::Vec3d& e = *expected_dy_px;
          expected = e[0] * u0 + e[1] * v0 + e[2];
        }
        if (measure_point(left, right, u0, v0, d0, min_gradient,
                          expected_dy_px ? &expected : nullptr, &dy)) {
          samples_.push_back({static_cast<float>(u0), static_cast<float>(v0), dy});
        }
      }
    }
  };
  measure_grid(params_.min_gradient);
  if (textured_ < params_.faint_points && params_.faint_min_gradient < params_.min_gradient) {
    measure_grid(params_.faint_min_gradient);  // a faint surface (the params say why)
  }
  return samples_;
}

bool RowAlignment::measure_point(const cv::Mat& left, const cv::Mat& right, int u0, int v0,
                                 double d0, double min_gradient, const double* expected_dy,
                                 float* dy_px) {
  const int h = params_.half_window_px;
  const int side = 2 * h + 1;
  const auto n = static_cast<float>(side * side);
  const double n_d = side * side;
  float* tmpl = template_.data();
  float* gx = gx_.data();
  float* gy = gy_.data();
  float* rp = right_.data();
  // The left patch, less its mean, and its gradients (central differences).
  float mean_t = 0.0F, mean_gx = 0.0F, mean_gy = 0.0F, mean_gxj = 0.0F;
  for (int j = -h, k = 0; j <= h; ++j) {
    const std::uint8_t* row = left.ptr<std::uint8_t>(v0 + j);
    const std::uint8_t* up = left.ptr<std::uint8_t>(v0 + j - 1);
    const std::uint8_t* down = left.ptr<std::uint8_t>(v0 + j + 1);
    for (int i = -h; i <= h; ++i, ++k) {
      const int u = u0 + i;
      tmpl[k] = row[u];
      gx[k] = 0.5F * static_cast<float>(row[u + 1] - row[u - 1]);
      gy[k] = 0.5F * static_cast<float>(down[u] - up[u]);
      mean_t += tmpl[k];
      mean_gx += gx[k];
      mean_gy += gy[k];
      mean_gxj += gx[k] * static_cast<float>(j);
    }
  }
  mean_t /= n;
  mean_gx /= n;
  mean_gy /= n;
  mean_gxj /= n;
  // Gauss-Newton on p = (column shift, row shift, shear), with the template's gradients
  // (centred, as the residual is): its normal matrix is the same at every step.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  double gy_energy = 0.0;
  for (int j = -h, k = 0; j <= h; ++j) {
    for (int i = -h; i <= h; ++i, ++k) {
      tmpl[k] -= mean_t;
      const Eigen::Vector3d jac(gx[k] - mean_gx, gy[k] - mean_gy,
                                gx[k] * static_cast<float>(j) - mean_gxj);
      normal += jac * jac.transpose();
      gy_energy += jac[1] * jac[1];
    }
  }
  if (std::sqrt(gy_energy / n_d) < min_gradient) {
    return false;  // no texture across the rows: the row offset cannot be seen here
  }
  const Eigen::LDLT<Eigen::Matrix3d> solver(normal);
  if (solver.info() != Eigen::Success || !(normal.determinant() > 1e-6)) {
    return false;
  }
  ++textured_;

  // The coarse search by the sum of absolute differences of mean-free patches, in integers
  // (a patch's mean rounded to a grey level): about the row the last fit expects, a pixel
  // each way; without one, down the whole reach at the disparity, then along the row about
  // the best row (36 candidates rather than the 105 of the whole rectangle).
  for (int k = 0; k < side * side; ++k) {
    template16_[static_cast<std::size_t>(k)] = static_cast<std::int16_t>(std::lround(tmpl[k]));
  }
  const std::int16_t* t16 = template16_.data();
  const int d_int = static_cast<int>(std::lround(d0));
  const auto cost_at = [&](int dx, int dy) {
    const int ur = u0 - d_int + dx;
    int sum = 0;
    for (int j = -h; j <= h; ++j) {
      const std::uint8_t* row = right.ptr<std::uint8_t>(v0 + dy + j) + ur;
      for (int i = -h; i <= h; ++i) {
        sum += row[i];
      }
    }
    const int mean_r = (sum + side * side / 2) / (side * side);
    int cost = 0;
    for (int j = -h, k = 0; j <= h; ++j) {
      const std::uint8_t* row = right.ptr<std::uint8_t>(v0 + dy + j) + ur;
      for (int i = -h; i <= h; ++i, ++k) {
        cost += std::abs(row[i] - mean_r - t16[k]);
      }
    }
    return cost;
  };
  const int reach = params_.search_rows_px;
  int best_dx = 0, best_dy = 0;
  int best = std::numeric_limits<int>::max();
  const auto search = [&](int dy_from, int dy_to, int dx_reach) {
    for (int dy = std::max(-reach, dy_from); dy <= std::min(reach, dy_to); ++dy) {
      for (int dx = -dx_reach; dx <= dx_reach; ++dx) {
        const int cost = cost_at(dx, dy);
        if (cost < best) {
          best = cost;
          best_dx = dx;
          best_dy = dy;
        }
      }
    }
  };
  if (expected_dy != nullptr) {
    const int centre = static_cast<int>(std::lround(*expected_dy));
    search(centre - 1, centre + 1, 1);
  } else {
    search(-reach, reach, 0);
    const int row_found = best_dy;
    search(row_found - 1, row_found + 1, params_.search_cols_px);
  }

  // The refinement: the right patch sampled at (u - d0 + a + s j, v + b).
  Eigen::Vector3d p(d0 - d_int + best_dx, best_dy, 0.0);
  const double reach_u = params_.search_cols_px + 1.0;
  const double reach_v = params_.search_rows_px + 1.0;
  double rms = 0.0;
  for (int it = 0; it < params_.iterations; ++it) {
    if (std::abs(p[1]) > reach_v || std::abs(p[0] - (d0 - d_int)) > reach_u + 1.0 ||
        std::abs(p[2]) > 0.5) {
      return false;  // walked off: no match the search would vouch for
    }
    // The patch's corners must sample inside the right view.
    const double x_min = u0 - d0 + p[0] - h - std::abs(p[2]) * h;
    const double x_max = u0 - d0 + p[0] + h + std::abs(p[2]) * h;
    if (x_min < 0.0 || x_max > right.cols - 2.0 || v0 - h + p[1] < 0.0 ||
        v0 + h + p[1] > right.rows - 2.0) {
      return false;
    }
    float mean_e = 0.0F;
    for (int j = -h, k = 0; j <= h; ++j) {
      const double y = v0 + j + p[1];
      const double x_row = u0 - d0 + p[0] + p[2] * j;
      for (int i = -h; i <= h; ++i, ++k) {
        rp[k] = sample(right, x_row + i, y);
        mean_e += rp[k];
      }
    }
    mean_e /= n;
    Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
    double sum_sq = 0.0;
    for (int j = -h, k = 0; j <= h; ++j) {
      for (int i = -h; i <= h; ++i, ++k) {
        const double e = static_cast<double>(rp[k] - mean_e - tmpl[k]);
        sum_sq += e * e;
        // The residual is mean-free, so the Jacobian need not be centred here.
        gradient += Eigen::Vector3d(gx[k], gy[k], static_cast<double>(gx[k]) * j) * e;
      }
    }
    rms = std::sqrt(sum_sq / n_d);
    const Eigen::Vector3d step = -solver.solve(gradient);
    p += step;
    if (step.cwiseAbs().maxCoeff() < 5e-3) {
      break;
    }
  }
  if (rms > params_.max_residual || std::abs(p[1]) > reach_v) {
    return false;
  }
  *dy_px = static_cast<float>(p[1]);
  return true;
}

}  // namespace stepguard
