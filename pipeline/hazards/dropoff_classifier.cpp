#include "pipeline/hazards/dropoff_classifier.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "pipeline/geometry/ground_geometry.h"
#include "pipeline/hazards/height_tally.h"

namespace stepguard {

namespace {

// Heights are histogrammed up to this far below the floor; deeper ones share the last bin.
constexpr double kHistogramDepthBelowFloorM = 3.0;
// A band narrower than this many rows cannot be told from noise.
constexpr int kMinBandRows = 3;

Side side_of(double mean_column, int width) {
  if (mean_column < width / 3.0) {
    return Side::kLeft;
  }
  if (mean_column >= 2.0 * width / 3.0) {
    return Side::kRight;
  }
  return Side::kCentre;
}

}  // namespace

std::uint64_t pixels_below(const HeightHistogram& histogram, double t_g_m, double bin_m) {
  // The first bin lying wholly deeper than T_G; the tolerance keeps a threshold that is a
  // whole number of bins (0.82 m in 1 cm bins) from rounding one bin deeper.
  const auto first = static_cast<std::size_t>(std::max(0.0, std::ceil(t_g_m / bin_m - 1e-6)));
  std::uint64_t deeper = 0;
  for (std::size_t k = first; k < histogram.counts.size(); ++k) {
    deeper += histogram.counts[k];
  }
  return deeper;
}

double share_below(const HeightHistogram& histogram, double t_g_m, double bin_m) {
  if (histogram.valid == 0) {
    return 0.0;
  }
  return static_cast<double>(pixels_below(histogram, t_g_m, bin_m)) / histogram.valid;
}

bool sub_predict(const HeightHistogram& histogram, double t_g_m, double t_r, double bin_m) {
  return share_below(histogram, t_g_m, bin_m) > t_r;
}

DropOffState predict(bool lower_positive, bool lower_readable, bool upper_positive,
                     bool upper_readable) {
  if (lower_positive) {
    return DropOffState::kDanger;
  }
  if (upper_positive) {
    return DropOffState::kWarning;
  }
  if (!lower_readable || !upper_readable) {
    return DropOffState::kUnknown;
  }
  return DropOffState::kSafe;
}

DropOffClassifier::DropOffClassifier(const DropOffParams& params, const RectifiedGeometry& geometry,
                                     const Mount& mount)
    : params_(params), geometry_(geometry), reference_height_m_(mount.camera_height_m) {
  const auto rows = static_cast<std::size_t>(geometry.size.height);
  height_coefficient_.resize(rows);
  row_floor_distance_m_.resize(rows);
  row_first_.resize(rows);
  row_end_.resize(rows);
  row_valid_.resize(rows);
  row_below_.resize(rows);
  if (!set_mount(mount)) {
    const auto band_rows = [](int first, int end) { return first < 0 ? 0 : end - first; };
    throw std::invalid_argument(
        "at camera height " + std::to_string(mount.camera_height_m) + " m and tilt " +
        std::to_string(mount.tilt_deg) + " deg the image holds " +
        std::to_string(band_rows(lower_first_, lower_end_)) + " rows of floor nearer than " +
        std::to_string(params.danger_distance_m) + " m and " +
        std::to_string(band_rows(upper_first_, upper_end_)) + " rows up to " +
        std::to_string(params.warning_distance_m) +
        " m; each band needs at least 3: adjust the mount or dropoff distances");
  }
  // Deep enough for the highest camera the tracker may report.
  const auto bins = static_cast<std::size_t>(std::ceil(
      (2.0 * mount.camera_height_m + kHistogramDepthBelowFloorM) / params.histogram_bin_m));
  lower_.counts.assign(bins, 0);
  upper_.counts.assign(bins, 0);
  lower_tally_.assign(bins + 1, 0);
  upper_tally_.assign(bins + 1, 0);
}

bool DropOffClassifier::set_mount(const Mount& mount) {
  const int rows = geometry_.size.height;
  const cv::Vec3d down = floor_down(mount);
  const double f_t = geometry_.fx_px * geometry_.baseline_m;
  // Rows run from far (top) to near (bottom); the bands are contiguous.
  int upper_first = -1, upper_end = -1, lower_first = -1, lower_end = -1;
  for (int v = 0; v < rows; ++v) {
    const auto i = static_cast<std::size_t>(v);
    const double distance = floor_distance_for_row(v, geometry_, mount);
    row_floor_distance_m_[i] = distance;
    if (distance < params_.danger_distance_m) {
      if (lower_first < 0) {
        lower_first = v;
      }
      lower_end = v + 1;
    } else if (distance < params_.warning_distance_m) {
      if (upper_first < 0) {
        upper_first = v;
      }
      upper_end = v + 1;
    }
  }
  const auto band_rows = [](int first, int end) { return first < 0 ? 0 : end - first; };
  if (band_rows(lower_first, lower_end) < kMinBandRows ||
      band_rows(upper_first, upper_end) < kMinBandRows) {
    if (!configured_) {  // the constructor's call: keep what was found for its message
      lower_first_ = lower_first, lower_end_ = lower_end;
      upper_first_ = upper_first, upper_end_ = upper_end;
    }
    return false;
  }
  upper_first_ = upper_first, upper_end_ = upper_end;
  lower_first_ = lower_first, lower_end_ = lower_end;
  // Eqs. 1 and 6 inverted, with roll: height below the camera along the floor normal n is
  // Z (n . r) = f T (n . r) / d for the pixel's ray r = ((u - cx) / fx, (v - cy) / fy, 1);
  // n . r is a per-row constant plus a per-column slope.
  column_slope_ = static_cast<float>(f_t * down[0] / geometry_.fx_px);
  for (int v = 0; v < rows; ++v) {
    height_coefficient_[static_cast<std::size_t>(v)] =
        static_cast<float>(f_t * (down[1] * (v - geometry_.cy_px) / geometry_.fy_px + down[2] -
                                  down[0] * geometry_.cx_px / geometry_.fx_px));
  }
  set_corridor(mount, down);
  // Heights are kept in the frame of the configured mount: shifted so that the tracked floor
  // lies at the configured camera height. T_G and the histograms then mean the same on every
  // frame, and threshold training and the operating curves apply to tracked frames as they
  // are.
  height_offset_m_ = static_cast<float>(reference_height_m_ - mount.camera_height_m);
  t_gl_m_ = reference_height_m_ + params_.t_gl_margin_m;
  t_gu_m_ = reference_height_m_ + params_.t_gu_margin_m;
  mount_ = mount;
  configured_ = true;
  return true;
}

void DropOffClassifier::set_corridor(const Mount& mount, const cv::Vec3d& down) {
  // The floor point of pixel (x, y) (x = (u - cx) / fx) lies h (l . r) / (n . r) to the side
  // of the heading, for the ray r = (x, y, 1), the floor's down normal n and its lateral
  // axis l = n x f: with n . r = n0 + nx x and l . r = l0 + lx x along a row, the columns
  // where it is +-W follow from a linear equation, and between them it is within W (it is
  // monotonic in x where the ray meets the floor, n . r > 0).
  const cv::Vec3d forward = cv::normalize(cv::Vec3d(0.0, 0.0, 1.0) - down[2] * down);
  const cv::Vec3d lateral = down.cross(forward);
  const double h = mount.camera_height_m;
  const double w = params_.corridor_half_width_m;
  const int width = geometry_.size.width;
  for (int v = 0; v < geometry_.size.height; ++v) {
    const double y = (v - geometry_.cy_px) / geometry_.fy_px;
    const double n0 = down[1] * y + down[2], nx = down[0];
    const double l0 = lateral[1] * y + lateral[2], lx = lateral[0];
    double x_lo = -std::numeric_limits<double>::infinity();
    double x_hi = std::numeric_limits<double>::infinity();
    for (const double side : {-1.0, 1.0}) {
      const double denominator = h * lx - side * w * nx;
      if (std::abs(denominator) < 1e-12) {
        continue;  // the floor never lies W to that side along this row
      }
      const double x = (side * w * n0 - h * l0) / denominator;
      if (n0 + nx * x <= 0.0) {
        continue;  // ... or only behind the horizon
      }
      (side < 0.0 ? x_lo : x_hi) = x;
    }
    if (x_lo > x_hi) {
      std::swap(x_lo, x_hi);
    }
    const double u_lo = std::max(0.0, std::ceil(geometry_.cx_px + geometry_.fx_px * x_lo));
    const double u_hi = std::min(static_cast<double>(width),
                                 std::floor(geometry_.cx_px + geometry_.fx_px * x_hi) + 1.0);
    const auto i = static_cast<std::size_t>(v);
    row_first_[i] = static_cast<int>(std::min(u_lo, static_cast<double>(width)));
    row_end_[i] = std::max(row_first_[i], static_cast<int>(std::max(u_hi, 0.0)));
  }
}

DropOffResult DropOffClassifier::classify(const cv::Mat& disparity16, const cv::Rect& roi,
                                          int min_valid_disparity16) {
  CV_Assert(disparity16.type() == CV_16SC1 && disparity16.size() == geometry_.size);
  const cv::Rect area = roi & cv::Rect(cv::Point(0, 0), geometry_.size);
  std::fill(lower_tally_.begin(), lower_tally_.end(), 0U);
  std::fill(upper_tally_.begin(), upper_tally_.end(), 0U);
  lower_.valid = lower_.pixels = upper_.valid = upper_.pixels = 0;
  const int min_d16 = std::max(1, min_valid_disparity16);
  std::int64_t lower_column_sum = 0, upper_column_sum = 0;
  std::uint32_t lower_below = 0, upper_below = 0;

  RowHeightParams heights;
  heights.slope16 = column_slope_ * 16.0F;
  heights.offset_m = height_offset_m_;
  heights.inverse_bin = static_cast<float>(1.0 / params_.histogram_bin_m);
  heights.min_d16 = min_d16;
  heights.last_bin = static_cast<int>(lower_.counts.size()) - 1;
  const int row_begin = std::max(area.y, upper_first_);
  const int row_end = std::min(area.y + area.height, lower_end_);
  for (int v = row_begin; v < row_end; ++v) {
    const auto i = static_cast<std::size_t>(v);
    const bool lower = v >= lower_first_;
    HeightHistogram& band = lower ? lower_ : upper_;
    heights.t_g_m = static_cast<float>(lower ? t_gl_m_ : t_gu_m_);
    heights.coefficient16 = height_coefficient_[i] * 16.0F;
    const int first = std::max(area.x, row_first_[i]);
    const int end = std::max(first, std::min(area.x + area.width, row_end_[i]));
    const RowTally tally =
        tally_row_heights(disparity16.ptr<std::int16_t>(v), first, end, heights,
                          histograms_ ? (lower ? lower_tally_ : upper_tally_).data() : nullptr);
    band.valid += tally.valid;
    band.pixels += static_cast<std::uint32_t>(end - first);
    row_valid_[i] = tally.valid;
    row_below_[i] = tally.below;
    (lower ? lower_below : upper_below) += tally.below;
    (lower ? lower_column_sum : upper_column_sum) += tally.column_sum;
  }
  // The tallies' last entry holds the pixels without depth.
  std::copy(lower_tally_.begin(), lower_tally_.end() - 1, lower_.counts.begin());
  std::copy(upper_tally_.begin(), upper_tally_.end() - 1, upper_.counts.begin());

  DropOffResult result;
  // Algorithm 1's ratio, from the exact count of pixels deeper than T_G (the histograms
  // hold the same pixels binned, for threshold training).
  const auto share = [](std::uint32_t part, std::uint32_t whole) {
    return whole ? static_cast<double>(part) / whole : 0.0;
  };
  result.lower_ratio = share(lower_below, lower_.valid);
  result.upper_ratio = share(upper_below, upper_.valid);
  result.lower_valid_share = share(lower_.valid, lower_.pixels);
  result.upper_valid_share = share(upper_.valid, upper_.pixels);
  const bool lower_readable =
      lower_.valid > 0 && result.lower_valid_share >= params_.min_valid_share;
  const bool upper_readable =
      upper_.valid > 0 && result.upper_valid_share >= params_.min_valid_share;
  // A band is positive when enough of its depth is below the floor, or, when depth is sparse
  // (drops often leave little texture or fall beyond the matcher's range), when the pixels
  // seen below the floor alone exceed T_R of the whole band: evidence of a drop is never
  // discarded for want of the rest.
  const bool lower_positive = (lower_readable && result.lower_ratio > params_.t_rl) ||
                              share(lower_below, lower_.pixels) > params_.t_rl;
  const bool upper_positive = (upper_readable && result.upper_ratio > params_.t_ru) ||
                              share(upper_below, upper_.pixels) > params_.t_ru;
  result.state = predict(lower_positive, lower_readable, upper_positive, upper_readable);

  // Where the edge is: the nearest row (from the bottom) of the deciding band that is mostly
  // below the floor.
  if (result.state == DropOffState::kDanger || result.state == DropOffState::kWarning) {
    const bool danger = result.state == DropOffState::kDanger;
    const int band_begin = std::max(row_begin, danger ? lower_first_ : upper_first_);
    const int band_end = std::min(row_end, danger ? lower_end_ : upper_end_);
    for (int v = band_end - 1; v >= band_begin; --v) {
      const auto i = static_cast<std::size_t>(v);
      const int first = std::max(area.x, row_first_[i]);
      const int end = std::min(area.x + area.width, row_end_[i]);
      const auto min_row_valid = static_cast<std::uint32_t>(std::max(0, end - first) / 4);
      if (row_valid_[i] > min_row_valid &&
          row_below_[i] >= params_.edge_row_share * row_valid_[i]) {
        result.distance_m = row_floor_distance_m_[i];
        break;
      }
    }
    const std::uint32_t below = danger ? lower_below : upper_below;
    if (below > 0) {
      result.side =
          side_of(static_cast<double>(danger ? lower_column_sum : upper_column_sum) / below,
                  geometry_.size.width);
    }
  }
  return result;
}

}  // namespace stepguard
