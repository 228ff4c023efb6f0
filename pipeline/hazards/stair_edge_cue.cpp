#include "pipeline/hazards/stair_edge_cue.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "pipeline/geometry/angles.h"

namespace stepguard {

namespace {

constexpr int kMaxLines = 64;

// A segment as the normalised line a x + b y + c = 0, its angle from the horizontal and
// where it crosses the image's centre column.
struct Line {
  double a = 0.0, b = 0.0, c = 0.0;
  double angle_deg = 0.0;  // -90..90, 0 horizontal
  double length = 0.0;
  double mid_u = 0.0;
  double row_at_centre = 0.0;
};

}  // namespace

StairEdgeCue::StairEdgeCue(const StairEdgeParams& params) : params_(params) {
  segments_.reserve(256);
}

StairEdgeResult StairEdgeCue::detect(const cv::Mat& grey) {
  StairEdgeResult result;
  if (grey.empty()) {
    return result;
  }
  cv::Canny(grey, edges_, 30, 90);
  const double min_length = params_.min_length_share * grey.cols;
  cv::HoughLinesP(edges_, segments_, 1.0, std::numbers::pi / 180.0, 30, min_length, 3.0);
  // The k longest, not near vertical (a stair edge seen from the front is near horizontal;
  // up to 60 degrees covers stairs seen side-on).
  std::array<Line, kMaxLines> lines{};
  int n = 0;
  const double centre_u = (grey.cols - 1) / 2.0;
  for (const cv::Vec4i& s : segments_) {
    const double dx = s[2] - s[0], dy = s[3] - s[1];
    Line l;
    l.length = std::hypot(dx, dy);
    l.angle_deg = std::atan(dy / (dx == 0.0 ? 1e-9 : dx)) * kDegreesPerRadian;
    if (std::abs(l.angle_deg) > 60.0) {
      continue;
    }
    l.a = -dy / l.length;
    l.b = dx / l.length;
    l.c = -(l.a * s[0] + l.b * s[1]);
    l.mid_u = (s[0] + s[2]) / 2.0;
    l.row_at_centre = -(l.a * centre_u + l.c) / l.b;
    if (n < kMaxLines) {
      lines[static_cast<std::size_t>(n++)] = l;
    } else {
      // Keep the longest: replace the shortest held.
      auto shortest =
          std::min_element(lines.begin(), lines.end(),
                           [](const Line& x, const Line& y) { return x.length < y.length; });
      if (shortest->length < l.length) {
        *shortest = l;
      }
    }
  }
  std::sort(lines.begin(), lines.begin() + n,
            [](const Line& x, const Line& y) { return x.length > y.length; });
  n = std::min(n, params_.best_lines);

  // Groups within group_deg of each other: for each line, those within group_deg of it.
  for (int seed = 0; seed < n; ++seed) {
    std::array<const Line*, kMaxLines> group{};
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const Line& l = lines[static_cast<std::size_t>(i)];
      if (std::abs(l.angle_deg - lines[static_cast<std::size_t>(seed)].angle_deg) >
          params_.group_deg / 2.0) {
        continue;
      }
      // One edge found twice (both sides of a shade step) counts once.
      bool duplicate = false;
      for (int j = 0; j < m; ++j) {
        duplicate = duplicate || std::abs(group[static_cast<std::size_t>(j)]->row_at_centre -
                                          l.row_at_centre) < 4.0;
      }
      if (!duplicate) {
        group[static_cast<std::size_t>(m++)] = &l;
      }
    }
    if (m < params_.min_lines) {
      continue;
    }
    // Concurrency (section 5.1.1): the point p minimising sum (l_i . p)^2.
    double sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0;
    for (int j = 0; j < m; ++j) {
      const Line& l = *group[static_cast<std::size_t>(j)];
      sxx += l.a * l.a;
      sxy += l.a * l.b;
      syy += l.b * l.b;
      sxz += l.a * l.c;
      syz += l.b * l.c;
    }
    const double det = sxx * syy - sxy * sxy;
    if (det > 1e-6 * m * m) {
      const double px = (-sxz * syy + syz * sxy) / det;
      const double py = (-syz * sxx + sxz * sxy) / det;
      double residual = 0.0;
      for (int j = 0; j < m; ++j) {
        const Line& l = *group[static_cast<std::size_t>(j)];
        const double d = l.a * px + l.b * py + l.c;
        residual += d * d;
      }
      const bool inside = px >= 0 && px < grey.cols && py >= 0 && py < grey.rows;
      if (std::sqrt(residual / m) > params_.max_residual_px || inside) {
        continue;
      }
    }  // else nearly parallel: the vanishing point is at infinity, which the paper accepts
    // Regular spacing down the image: the gaps between consecutive edges at the centre
    // column stay within max_spacing_ratio of each other (perspective shrinks them
    // smoothly; texture lines fall anywhere).
    std::array<double, kMaxLines> rows{};
    for (int j = 0; j < m; ++j) {
      rows[static_cast<std::size_t>(j)] = group[static_cast<std::size_t>(j)]->row_at_centre;
    }
    std::sort(rows.begin(), rows.begin() + m);
    double gap_min = 1e9, gap_max = 0.0;
    for (int j = 0; j + 1 < m; ++j) {
      const double gap = rows[static_cast<std::size_t>(j + 1)] - rows[static_cast<std::size_t>(j)];
      gap_min = std::min(gap_min, gap);
      gap_max = std::max(gap_max, gap);
    }
    if (gap_min < 4.0 || gap_max > params_.max_spacing_ratio * gap_min) {
      continue;
    }
    if (m > result.lines) {
      result.possible = true;
      result.lines = m;
      double u = 0.0;
      for (int j = 0; j < m; ++j) {
        u += group[static_cast<std::size_t>(j)]->mid_u;
      }
      result.centre_u_px = u / m;
    }
  }
  return result;
}

}  // namespace stepguard
