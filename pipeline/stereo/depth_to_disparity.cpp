#include "pipeline/stereo/depth_to_disparity.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stepguard {

namespace {

// The working coordinate whose pixel holds the centre of sensor pixel i: centres scale as
// (i + 0.5) * out / in, the convention of the rectified geometry.
std::vector<int> bins(int in, int out) {
  std::vector<int> of(static_cast<std::size_t>(in));
  for (int i = 0; i < in; ++i) {
    const double centre = (i + 0.5) * out / in;
    of[static_cast<std::size_t>(i)] = std::clamp(static_cast<int>(centre), 0, out - 1);
  }
  return of;
}

std::vector<int> counts(const std::vector<int>& of, int out) {
  std::vector<int> n(static_cast<std::size_t>(out), 0);
  for (int o : of) {
    ++n[static_cast<std::size_t>(o)];
  }
  return n;
}

}  // namespace

DepthToDisparity::DepthToDisparity(cv::Size depth_size, const RectifiedGeometry& geometry,
                                   int min_disparity_px, const DepthConversionParams& params)
    : depth_size_(depth_size),
      working_size_(geometry.size),
      fx_baseline_(geometry.fx_px * geometry.baseline_m),
      invalid16_(static_cast<std::int16_t>((min_disparity_px - 1) * 16)),
      min16_(static_cast<std::int16_t>(min_disparity_px * 16)),
      min_valid_share_(params.min_valid_share) {
  if (depth_size.width < working_size_.width || depth_size.height < working_size_.height) {
    throw std::invalid_argument(
        "depth frames of " + std::to_string(depth_size.width) + "x" +
        std::to_string(depth_size.height) + " are smaller than the working resolution " +
        std::to_string(working_size_.width) + "x" + std::to_string(working_size_.height));
  }
  const std::vector<int> column_of = bins(depth_size.width, working_size_.width);
  row_of_ = bins(depth_size.height, working_size_.height);
  columns_in_ = counts(column_of, working_size_.width);
  column_first_.assign(columns_in_.size(), 0);
  for (std::size_t o = 1; o < columns_in_.size(); ++o) {
    column_first_[o] = column_first_[o - 1] + columns_in_[o - 1];
  }
  rows_in_ = counts(row_of_, working_size_.height);
  sum_.assign(static_cast<std::size_t>(working_size_.width), 0);
  readings_.assign(static_cast<std::size_t>(working_size_.width), 0);
}

void DepthToDisparity::convert(const cv::Mat& depth, double units_per_m, cv::Mat& disparity16) {
  if (depth.size() != depth_size_ || depth.type() != CV_16UC1) {
    throw std::invalid_argument(
        "depth frame is " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
        " (type " + std::to_string(depth.type()) + "), expected CV_16U " +
        std::to_string(depth_size_.width) + "x" + std::to_string(depth_size_.height));
  }
  disparity16.create(working_size_, CV_16SC1);
  // d16 = 16 fx T / Z and Z = mean / units_per_m: one division per working pixel, none per
  // sensor pixel (a VFP division is some 20 cycles on the Cortex-A8).
  const double scale16 = 16.0 * fx_baseline_ * units_per_m;
  int y = 0;
  while (y < depth_size_.height) {
    const int out_row = row_of_[static_cast<std::size_t>(y)];
    std::fill(sum_.begin(), sum_.end(), 0U);
    std::fill(readings_.begin(), readings_.end(), 0U);
    for (; y < depth_size_.height && row_of_[static_cast<std::size_t>(y)] == out_row; ++y) {
      // Each working column's sensor pixels are one contiguous run: summed in registers,
      // no table lookup or scattered add per sensor pixel (BM_DepthToDisparity: 902 to 555
      // us at 320x240, 483 to 260 us at 160x120, on this x86-64).
      const std::uint16_t* in = depth.ptr<std::uint16_t>(y);
      for (std::size_t o = 0; o < sum_.size(); ++o) {
        std::uint32_t sum = 0;
        std::uint32_t readings = 0;
        const int end = column_first_[o] + columns_in_[o];
        for (int x = column_first_[o]; x < end; ++x) {
          sum += in[x];
          readings += in[x] != 0 ? 1U : 0U;
        }
        sum_[o] += sum;
        readings_[o] += readings;
      }
    }
    std::int16_t* out = disparity16.ptr<std::int16_t>(out_row);
    const int rows = rows_in_[static_cast<std::size_t>(out_row)];
    for (int x = 0; x < working_size_.width; ++x) {
      const auto xs = static_cast<std::size_t>(x);
      const double cells = static_cast<double>(rows * columns_in_[xs]);
      if (readings_[xs] == 0 || readings_[xs] < min_valid_share_ * cells) {
        out[x] = invalid16_;
        continue;
      }
      const double d16 = scale16 * readings_[xs] / sum_[xs];
      out[x] =
          d16 >= min16_ && d16 < 32767.0 ? static_cast<std::int16_t>(std::lround(d16)) : invalid16_;
    }
  }
}

}  // namespace stepguard
