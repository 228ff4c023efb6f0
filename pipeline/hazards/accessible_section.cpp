#include "pipeline/hazards/accessible_section.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/geometry/angles.h"
#include "pipeline/geometry/ground_geometry.h"

namespace stepguard {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

}  // namespace

void AccessibleSection::Sums::add(const Sums& o) {
  n += o.n;
  u += o.u;
  v += o.v;
  d += o.d;
  uu += o.uu;
  uv += o.uv;
  vv += o.vv;
  ud += o.ud;
  vd += o.vd;
}

AccessibleSection::AccessibleSection(const AccessibleSectionParams& params,
                                     const RectifiedGeometry& geometry)
    : params_(params), geometry_(geometry) {
  const double scale = geometry.size.height / 480.0;
  fine_px_ = std::max(4, static_cast<int>(std::lround(params_.fine_block_px * scale)));
  cols_ = std::max(1, geometry.size.width / fine_px_);
  rows_ = std::max(1, geometry.size.height / fine_px_);
  const auto cells = static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_);
  sums_.resize(cells);
  row_.resize(static_cast<std::size_t>(cols_));
  score_.create(rows_, cols_, CV_32F);
  deviation_.create(rows_, cols_, CV_32F);
  heap_.resize(5 * cells + 1);  // every block is pushed at most 5 times
  done_.resize(cells);
}

AccessibleSection::Sums AccessibleSection::absolute(int r, int c) const {
  const BlockSums& b = sums_[static_cast<std::size_t>(r * cols_ + c)];
  const double u0 = c * fine_px_, v0 = r * fine_px_, n = b.n;
  Sums s;
  s.n = n;
  s.u = b.u + n * u0;
  s.v = b.v + n * v0;
  s.d = static_cast<double>(b.d) / 16.0;
  s.uu = b.uu + 2.0 * u0 * b.u + n * u0 * u0;
  s.vv = b.vv + 2.0 * v0 * b.v + n * v0 * v0;
  s.uv = b.uv + u0 * b.v + v0 * b.u + n * u0 * v0;
  s.ud = (static_cast<double>(b.ud) + u0 * static_cast<double>(b.d)) / 16.0;
  s.vd = (static_cast<double>(b.vd) + v0 * static_cast<double>(b.d)) / 16.0;
  return s;
}

float AccessibleSection::deviation(const Sums& s, int pixels, const Mount& floor) const {
  if (s.n < params_.min_valid_share * pixels || s.n < 6) {
    return kInf;
  }
  // Least squares d = a u + b v + c about the block's centroid (eq. 1's gradient).
  const double mu = s.u / s.n, mv = s.v / s.n, md = s.d / s.n;
  const double cuu = s.uu / s.n - mu * mu, cuv = s.uv / s.n - mu * mv, cvv = s.vv / s.n - mv * mv;
  const double cud = s.ud / s.n - mu * md, cvd = s.vd / s.n - mv * md;
  const double det = cuu * cvv - cuv * cuv;
  if (det <= 1e-9 * (cuu + cvv) * (cuu + cvv) || md <= 0.0) {
    return kInf;  // the valid pixels lie on a line: no plane
  }
  const double a = (cvv * cud - cuv * cvd) / det;
  const double b = (cuu * cvd - cuv * cud) / det;
  // Eq. 3's orientation, against the floor's own gradient direction: the angle between
  // the two gradients from their cross and dot products (one atan2 a block).
  const double angle = std::atan2(a * floor_b_ - b * floor_a_, a * floor_a_ + b * floor_b_);
  const double angle_dev = std::abs(angle) * kDegreesPerRadian / params_.angle_tolerance_deg;
  const double magnitude_sq = (a * a + b * b) * inv_floor_gradient_sq_;
  const double magnitude_dev = magnitude_sq > 0.0
                                   ? std::abs(0.5 * std::log(magnitude_sq)) * inv_log_ratio_
                                   : std::numeric_limits<double>::max();
  // Height above the floor along the ray: the floor's disparity there over the block's.
  const double floor_d = floor_a_ * mu + floor_b_ * mv + floor_c_;
  const double height_m = floor.camera_height_m * (1.0 - floor_d / md);
  const double height_dev = std::abs(height_m) / params_.height_tolerance_m;
  return static_cast<float>(std::max({angle_dev, magnitude_dev, height_dev}));
}

FreePath AccessibleSection::compute(const cv::Mat& disparity16, const cv::Rect& roi,
                                    int min_valid_disparity16, const Mount& floor) {
  const DisparityPlane plane = floor_disparity_plane(floor, geometry_);
  floor_a_ = plane.a;
  floor_b_ = plane.b;
  floor_c_ = plane.c;
  inv_floor_gradient_sq_ = 1.0 / (plane.a * plane.a + plane.b * plane.b);
  inv_log_ratio_ = 1.0 / std::log(params_.gradient_ratio);
  std::fill(sums_.begin(), sums_.end(), BlockSums{});
  const cv::Rect area = roi & cv::Rect(0, 0, cols_ * fine_px_, rows_ * fine_px_);
  const int min_d16 = std::max(1, min_valid_disparity16);
  for (int v = area.y; v < area.y + area.height; ++v) {
    const auto* row = disparity16.ptr<std::int16_t>(v);
    std::fill(row_.begin(), row_.end(), RowSums{});
    // Block by block, so that no pixel pays a division (the Cortex-A8 has no divider).
    for (int c = area.x / fine_px_; c * fine_px_ < area.x + area.width; ++c) {
      const int u0 = c * fine_px_;
      const int from = std::max(u0, area.x), to = std::min(u0 + fine_px_, area.x + area.width);
      RowSums s;
      for (int u = from; u < to; ++u) {
        const std::int32_t d16 = row[u];
        if (d16 >= min_d16) {
          const std::int32_t du = u - u0;
          ++s.n;
          s.u += du;
          s.uu += du * du;
          s.d += d16;
          s.ud += du * d16;
        }
      }
      row_[static_cast<std::size_t>(c)] = s;
    }
    const int r = v / fine_px_;
    const std::int32_t dv = v - r * fine_px_;
    BlockSums* blocks = &sums_[static_cast<std::size_t>(r * cols_)];
    for (int c = 0; c < cols_; ++c) {
      const RowSums& s = row_[static_cast<std::size_t>(c)];
      BlockSums& b = blocks[c];
      b.n += s.n;
      b.u += s.u;
      b.v += dv * s.n;
      b.uu += s.uu;
      b.uv += dv * s.u;
      b.vv += dv * dv * s.n;
      b.d += s.d;
      b.ud += s.ud;
      b.vd += dv * s.d;
    }
  }
  // The fine blocks' verdicts; a fine block too sparse to read takes its coarse block's
  // (the paper's 32 x 32: factor fine blocks a side).
  const int factor = std::max(1, params_.block_px / std::max(1, params_.fine_block_px));
  const int fine_pixels = fine_px_ * fine_px_;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      float dev = deviation(absolute(r, c), fine_pixels, floor);
      if (!std::isfinite(dev) && factor > 1) {
        Sums coarse;
        const int r0 = r / factor * factor, c0 = c / factor * factor;
        for (int rr = r0; rr < std::min(rows_, r0 + factor); ++rr) {
          for (int cc = c0; cc < std::min(cols_, c0 + factor); ++cc) {
            coarse.add(absolute(rr, cc));
          }
        }
        dev = deviation(coarse, fine_pixels * factor * factor, floor);
      }
      deviation_.at<float>(r, c) = dev;
    }
  }

  // Grown from the bottom row (section 4.3): each block's score is the least, over paths
  // of 4-neighbours from the bottom row, of the largest deviation on the path.
  // (std::fill: cv::Mat::setTo allocates a scalar buffer on every call.)
  std::fill(score_.begin<float>(), score_.end<float>(), kInf);
  std::fill(done_.begin(), done_.end(), 0);
  HeapEntry* heap = heap_.data();
  std::size_t size = 0;
  const auto greater = [](const HeapEntry& x, const HeapEntry& y) { return x.score > y.score; };
  const auto push = [&](float score, int index) {
    heap[size++] = {score, index};
    std::push_heap(heap, heap + size, greater);
  };
  for (int c = 0; c < cols_; ++c) {
    const float dev = deviation_.at<float>(rows_ - 1, c);
    if (std::isfinite(dev)) {
      score_.at<float>(rows_ - 1, c) = dev;
      push(dev, (rows_ - 1) * cols_ + c);
    }
  }
  while (size > 0) {
    std::pop_heap(heap, heap + size, greater);
    const HeapEntry top = heap[--size];
    if (done_[static_cast<std::size_t>(top.index)]) {
      continue;
    }
    done_[static_cast<std::size_t>(top.index)] = 1;
    const int r = top.index / cols_, c = top.index % cols_;
    const int neighbours[4][2] = {{r - 1, c}, {r + 1, c}, {r, c - 1}, {r, c + 1}};
    for (const auto& [nr, nc] : neighbours) {
      if (nr < 0 || nr >= rows_ || nc < 0 || nc >= cols_ ||
          done_[static_cast<std::size_t>(nr * cols_ + nc)]) {
        continue;
      }
      const float candidate = std::max(top.score, deviation_.at<float>(nr, nc));
      if (candidate < score_.at<float>(nr, nc)) {
        score_.at<float>(nr, nc) = candidate;
        push(candidate, nr * cols_ + nc);
      }
    }
  }

  // The free path: the column of accessible blocks reaching furthest ahead (the one
  // nearest the middle among those within 5 % of it), and the section's width there.
  FreePath path;
  const auto floor_point = [&](double u, double v) {
    const double d = plane.at(u, v);
    return ground_point(u, v, d > 0.0 ? geometry_.fx_px * geometry_.baseline_m / d : 0.0, geometry_,
                        floor);
  };
  int accessible = 0;
  double best_reach = -1.0;
  for (int c = 0; c < cols_; ++c) {
    for (int r = 0; r < rows_; ++r) {
      if (score_.at<float>(r, c) <= 1.0F) {
        ++accessible;
      }
    }
  }
  int best_col = -1;
  for (int pass = 0; pass < 2; ++pass) {
    for (int c = 0; c < cols_; ++c) {
      int top_row = -1;
      for (int r = 0; r < rows_ && top_row < 0; ++r) {
        if (score_.at<float>(r, c) <= 1.0F) {
          top_row = r;
        }
      }
      if (top_row < 0) {
        continue;
      }
      const double reach = floor_point((c + 0.5) * fine_px_, top_row * fine_px_).forward_m;
      if (pass == 0) {
        best_reach = std::max(best_reach, reach);
      } else if (reach >= 0.95 * best_reach &&
                 (best_col < 0 ||
                  std::abs(c - (cols_ - 1) / 2.0) < std::abs(best_col - (cols_ - 1) / 2.0))) {
        best_col = c;
      }
    }
  }
  path.accessible_share = static_cast<double>(accessible) / (rows_ * cols_);
  if (best_col < 0) {
    return path;
  }
  path.seen = true;
  path.reach_m = best_reach;
  int top_row = 0;
  while (score_.at<float>(top_row, best_col) > 1.0F) {
    ++top_row;
  }
  const GroundPoint far = floor_point((best_col + 0.5) * fine_px_, top_row * fine_px_);
  path.bearing_deg = std::atan2(far.lateral_m, far.forward_m) * kDegreesPerRadian;
  // Width: the run of accessible blocks through the free path's column, in the block row
  // width_at_m ahead (or the furthest row it reaches, if nearer).
  const double v_width = row_for_floor_distance(params_.width_at_m, geometry_, floor);
  const double r_width_real = std::isfinite(v_width) ? v_width / fine_px_ : rows_ - 1.0;
  const int r_width =
      static_cast<int>(std::clamp(r_width_real, static_cast<double>(top_row), rows_ - 1.0));
  if (score_.at<float>(r_width, best_col) <= 1.0F) {
    int left = best_col, right = best_col;
    while (left > 0 && score_.at<float>(r_width, left - 1) <= 1.0F) {
      --left;
    }
    while (right + 1 < cols_ && score_.at<float>(r_width, right + 1) <= 1.0F) {
      ++right;
    }
    const double v = (r_width + 0.5) * fine_px_;
    path.width_m = floor_point((right + 1.0) * fine_px_, v).lateral_m -
                   floor_point(left * fine_px_, v).lateral_m;
  }
  return path;
}

void AccessibleSection::mask(double threshold, cv::Mat& out) const {
  out.create(geometry_.size, CV_8U);
  out.setTo(0);
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      if (static_cast<double>(score_.at<float>(r, c)) <= threshold) {
        out(cv::Rect(c * fine_px_, r * fine_px_, fine_px_, fine_px_)).setTo(255);
      }
    }
  }
}

}  // namespace stepguard
