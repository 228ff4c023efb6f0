#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/hazards/staircase_detector.h"

// The staircase detector's step edges, pixel by pixel (staircase-detection-modelling-rgbd.txt,
// section 5.2: the model's tread is the distance between consecutive step edges).

namespace stepguard {

double StaircaseDetector::pixel_quantile(int level, double a_f, double a_l, double share,
                                         double b_f, double b_l, double b_lo, double b_hi) const {
  double q = std::numeric_limits<double>::quiet_NaN();
  pixel_quantiles(level, a_f, a_l, share, b_f, b_l, b_lo, b_hi, 1, 1, &q);
  return q;
}

void StaircaseDetector::pixel_quantiles(int level, double a_f, double a_l, double share, double b_f,
                                        double b_l, double b_lo, double b_hi, int bands,
                                        std::uint32_t min_pixels, double* out) const {
  // Projections from -(max_range_m + 1) to +(max_range_m + 1) m in 1 cm bins, a histogram
  // per band.
  bands = std::clamp(bands, 1, kMaxBands);
  const std::size_t bins = histogram_.size() / kMaxBands;
  std::fill(histogram_.begin(), histogram_.begin() + static_cast<std::ptrdiff_t>(bins) * bands, 0U);
  std::fill(band_total_.begin(), band_total_.end(), 0U);
  const double offset = 0.5 * static_cast<double>(bins - 1) / 100.0;
  const double band_k = bands / std::max(b_hi - b_lo, 1e-9);
  const double depth_k = geometry_.fx_px * geometry_.baseline_m * 16.0;
  // Only the pixels at the level's height: a cell of a tread beside an occluder (a person
  // on the stairs, a post) holds some of the occluder's depth, which the matcher's window
  // spreads past its silhouette, and those, nearer than the tread, would be its edge.
  const double level_h = levels_[static_cast<std::size_t>(level)].height_m;
  const double h_lo = level_h - params_.level_tolerance_m;
  const double h_hi = level_h + params_.level_tolerance_m;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      const int region = label_[static_cast<std::size_t>(r * cols_ + c)];
      if (region < 0 || region_level_[static_cast<std::size_t>(region)] != level) {
        continue;
      }
      const cv::Rect cell = cv::Rect(c * cell_px_, r * cell_px_, cell_px_, cell_px_) & area_;
      for (int v = cell.y; v < cell.y + cell.height; ++v) {
        const double y = (v - geometry_.cy_px) / geometry_.fy_px;
        const auto* row = disparity16_->ptr<std::int16_t>(v);
        for (int u = cell.x; u < cell.x + cell.width; ++u) {
          if (row[u] < min_d16_) {
            continue;
          }
          const double z = depth_k / row[u];
          const double x = column_x_[static_cast<std::size_t>(u)];
          const double h = camera_height_m_ - z * (down_[0] * x + down_[1] * y + down_[2]);
          if (h < h_lo || h > h_hi) {
            continue;
          }
          const double f = z * (forward_[0] * x + forward_[1] * y + forward_[2]);
          const double l = z * (lateral_[0] * x + lateral_[1] * y + lateral_[2]);
          const double b = f * b_f + l * b_l;
          if (b < b_lo || b > b_hi) {
            continue;
          }
          const int band = std::min(bands - 1, static_cast<int>((b - b_lo) * band_k));
          const double bin = std::round((f * a_f + l * a_l + offset) * 100.0);
          if (bin >= 0.0 && bin < static_cast<double>(bins)) {
            ++histogram_[static_cast<std::size_t>(band) * bins + static_cast<std::size_t>(bin)];
            ++band_total_[static_cast<std::size_t>(band)];
          }
        }
      }
    }
  }
  for (int band = 0; band < bands; ++band) {
    const std::uint32_t total = band_total_[static_cast<std::size_t>(band)];
    out[band] = std::numeric_limits<double>::quiet_NaN();
    if (total == 0 || total < min_pixels) {
      continue;  // no pixel, or too few, in the window
    }
    const std::uint32_t* histogram = &histogram_[static_cast<std::size_t>(band) * bins];
    const auto wanted = static_cast<std::uint64_t>(share * static_cast<double>(total - 1));
    std::uint64_t seen = 0;
    out[band] = static_cast<double>(bins - 1) / 100.0 - offset;
    for (std::size_t i = 0; i < bins; ++i) {
      if (seen + histogram[i] > wanted) {
        // Linear within the bin, which spans bin centre +-0.5 cm.
        const double within = (static_cast<double>(wanted - seen) + 0.5) / histogram[i];
        out[band] = (static_cast<double>(i) - 0.5 + within) / 100.0 - offset;
        break;
      }
      seen += histogram[i];
    }
  }
}

}  // namespace stepguard
