#include "pipeline/stereo/block_matcher.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <opencv2/calib3d.hpp>

namespace stepguard {

namespace {

constexpr int kPad = kKernelPad;  // elements the kernels may read or write past a row's end
constexpr int kMaxBlock = 21;
constexpr std::int16_t kNoCost = 32767;  // above every window cost

}  // namespace

BlockMatcher::BlockMatcher(const MatcherParams& params, const DisparityRange& range, cv::Size size,
                           const BlockKernels* kernels)
    : kernels_(kernels ? *kernels : best_block_kernels()),
      rules_{params.uniqueness_ratio, params.texture_threshold, params.prefilter_cap,
             params.lr_max_diff_px},
      range_(range),
      size_(size),
      half_(range.block_size_px / 2),
      stride_(size.width + kPad),
      window_margin_(range.num_disparities + kPad),
      window_stride_(size.width + 2 * (range.num_disparities + kPad)),
      speckle_window_px_(params.speckle_window_px),
      speckle_range_px_(params.speckle_range_px) {
  const int block = range.block_size_px;
  if (block > kMaxBlock || block % 2 == 0 || block * block * 2 * params.prefilter_cap >= kNoCost) {
    throw std::invalid_argument(
        "matcher.block_size_px: the guided matcher takes an odd window of at most " +
        std::to_string(kMaxBlock) +
        " px whose costs (window^2 x 2 x matcher.prefilter_cap) stay "
        "below 32767, got a window of " +
        std::to_string(block) + " px with a cap of " + std::to_string(params.prefilter_cap));
  }
  if (range.min_disparity_px < 0) {
    throw std::invalid_argument("the guided matcher searches non-negative disparities only");
  }
  const int x0 = range.max_disparity_px() + half_;
  const int width = size.width - x0 - half_;
  if (width < size.width / 4 || size.height <= 2 * half_) {
    throw std::invalid_argument("disparity search " + std::to_string(range.min_disparity_px) +
                                ".." + std::to_string(range.max_disparity_px()) +
                                " px leaves too few matchable columns at width " +
                                std::to_string(size.width) + "; raise matcher.min_depth_m");
  }
  valid_roi_ = cv::Rect(x0, half_, width, size.height - 2 * half_);
  const auto stride = static_cast<std::size_t>(stride_);
  const auto rows = static_cast<std::size_t>(size.height);
  const auto disparities = static_cast<std::size_t>(range.num_disparities);
  const auto cap = static_cast<std::uint8_t>(rules_.prefilter_cap);
  left_.assign(rows * stride, cap);
  right_.assign(rows * stride, cap);
  cap_row_.assign(stride, cap);
  column_costs_.assign(disparities * stride, 0);
  window_costs_.assign(disparities * static_cast<std::size_t>(window_stride_), kNoCost);
  column_texture_.assign(stride, 0);
  window_texture_.assign(stride, 0);
  best_cost_.assign(stride, 0);
  best_d_.assign(stride, 0);
  second_cost_.assign(stride, 0);
  right_best_d_.assign(stride, 0);
  cost_below_.assign(stride, 0);
  cost_above_.assign(stride, 0);
  right_d_.assign(stride, 0);
  decided_.assign(stride, 0);
  if (speckle_window_px_ > 0) {
    // filterSpeckles' scratch: an int label and a byte per pixel, and a point per pixel.
    speckle_buffer_.create(1, size.width * size.height * 13, CV_8U);
  }
}

std::uint16_t* BlockMatcher::column(int d) {
  return d < 0 ? column_texture_.data()
               : column_costs_.data() +
                     static_cast<std::ptrdiff_t>(d - range_.min_disparity_px) * stride_;
}

std::int16_t* BlockMatcher::window_row(int d) {
  return window_costs_.data() +
         static_cast<std::ptrdiff_t>(d - range_.min_disparity_px) * window_stride_ + window_margin_;
}

void BlockMatcher::prefilter(const cv::Mat& image, std::uint8_t* out) const {
  const int width = size_.width;
  const int cap = rules_.prefilter_cap;
  for (int y = 0; y < size_.height; ++y) {
    std::uint8_t* dst = out + static_cast<std::ptrdiff_t>(y) * stride_;
    dst[0] = static_cast<std::uint8_t>(cap);
    dst[width - 1] = static_cast<std::uint8_t>(cap);
    kernels_.prefilter_row(image.ptr<std::uint8_t>(std::max(y - 1, 0)), image.ptr<std::uint8_t>(y),
                           image.ptr<std::uint8_t>(std::min(y + 1, size_.height - 1)), width, cap,
                           dst);
  }
}

// Column costs of disparity d from scratch: the SAD of rows y_first..y_last, column by
// column. The texture channel is d = -1: |left - cap|.
void BlockMatcher::add_rows(int d, int y_first, int y_last) {
  const int x_begin = range_.max_disparity_px();
  std::uint16_t* sums = column(d);
  std::fill(sums + x_begin, sums + stride_, std::uint16_t{0});
  for (int y = y_first; y <= y_last; ++y) {
    const std::uint8_t* l = left_.data() + static_cast<std::ptrdiff_t>(y) * stride_;
    const std::uint8_t* r =
        d < 0 ? cap_row_.data() : right_.data() + static_cast<std::ptrdiff_t>(y) * stride_ - d;
    kernels_.add_row(l, r, sums, x_begin, size_.width);
  }
}

// Moves the column costs of disparities d_first..d_last down one row: row y_in enters the
// window, y_out leaves. The texture channel is d = -1 alone.
void BlockMatcher::slide_rows(int d_first, int d_last, int y_in, int y_out) {
  const std::uint8_t* l_in = left_.data() + static_cast<std::ptrdiff_t>(y_in) * stride_;
  const std::uint8_t* l_out = left_.data() + static_cast<std::ptrdiff_t>(y_out) * stride_;
  const int x_begin = range_.max_disparity_px();
  if (d_first < 0) {
    kernels_.slide_band(l_in, cap_row_.data(), l_out, cap_row_.data(), 0, 1, column(-1), 0, x_begin,
                        size_.width);
    return;
  }
  kernels_.slide_band(l_in, right_.data() + static_cast<std::ptrdiff_t>(y_in) * stride_, l_out,
                      right_.data() + static_cast<std::ptrdiff_t>(y_out) * stride_, d_first,
                      d_last - d_first + 1, column(d_first), stride_, x_begin, size_.width);
}

void BlockMatcher::match_row(int lo, int hi, std::int16_t* out) {
  const int x_first = valid_roi_.x;
  const int x_end = valid_roi_.x + valid_roi_.width;
  kernels_.window_band(column_texture_.data(), 0, 1, x_first, x_end, half_, window_texture_.data(),
                       0);
  kernels_.window_band(column(lo), stride_, hi - lo + 1, x_first, x_end, half_, window_row(lo),
                       window_stride_);
  const std::int16_t* rows_at_lo = window_row(lo);
  const std::ptrdiff_t row_step = window_stride_;
  kernels_.best_over_band(rows_at_lo, row_step, lo, hi, x_first, x_end, best_cost_.data(),
                          best_d_.data(), second_cost_.data(), cost_below_.data(),
                          cost_above_.data());
  // The right image's best disparity per column over the same costs: the window at left
  // column xr + d is the right window at xr. Costs outside the matchable columns hold
  // kNoCost, so they never win.
  const bool check_right = rules_.lr_max_diff_px >= 0;
  if (check_right) {
    kernels_.right_best_over_band(rows_at_lo, row_step, lo, hi, x_first - hi, x_end - lo,
                                  right_best_d_.data());
  }
  // The right pixel's best is gathered here: a lookup per pixel that vector registers do
  // not do. The rules then run on whole registers.
  if (check_right) {
    for (int x = x_first; x < x_end; ++x) {
      const auto i = static_cast<std::size_t>(x);
      right_d_[i] = right_best_d_[static_cast<std::size_t>(x - best_d_[i])];
    }
  }
  DecideRow row;
  row.texture = window_texture_.data();
  row.best_cost = best_cost_.data();
  row.best_d = best_d_.data();
  row.second_cost = second_cost_.data();
  row.cost_below = cost_below_.data();
  row.cost_above = cost_above_.data();
  row.right_d = check_right ? right_d_.data() : nullptr;
  row.lo = lo;
  row.hi = hi;
  row.texture_threshold = rules_.texture_threshold;
  row.uniqueness_ratio = rules_.uniqueness_ratio;
  row.lr_max_diff_px = rules_.lr_max_diff_px;
  row.invalid = static_cast<std::int16_t>((range_.min_disparity_px - 1) * 16);
  // Into a padded row: the kernel may write a register past x_end.
  kernels_.decide_row(row, x_first, x_end, decided_.data());
  std::copy(decided_.begin() + x_first, decided_.begin() + x_end, out + x_first);
}

void BlockMatcher::compute(const cv::Mat& left, const cv::Mat& right, const SearchBands& bands,
                           cv::Mat& disparity16) {
  CV_Assert(left.type() == CV_8UC1 && right.type() == CV_8UC1 && left.size() == size_ &&
            right.size() == size_);
  CV_Assert(bands.lo.size() == static_cast<std::size_t>(size_.height) &&
            bands.hi.size() == bands.lo.size());
  disparity16.create(size_, CV_16S);
  const auto invalid = static_cast<std::int16_t>((range_.min_disparity_px - 1) * 16);
  // What match_row() does not write: the rows and columns outside the valid region. (Not
  // Mat::setTo, which allocates on every call in OpenCV 4.6.)
  const int x_first = valid_roi_.x;
  const int x_end = valid_roi_.x + valid_roi_.width;
  for (int y = 0; y < size_.height; ++y) {
    std::int16_t* row = disparity16.ptr<std::int16_t>(y);
    if (y < valid_roi_.y || y >= valid_roi_.y + valid_roi_.height) {
      std::fill(row, row + size_.width, invalid);
    } else {
      std::fill(row, row + x_first, invalid);
      std::fill(row + x_end, row + size_.width, invalid);
    }
  }
  prefilter(left, left_.data());
  prefilter(right, right_.data());
  const int first = range_.min_disparity_px;
  const int last = range_.max_disparity_px();
  kept_lo_ = 0;
  kept_hi_ = -1;
  for (int y = valid_roi_.y; y < valid_roi_.y + valid_roi_.height; ++y) {
    const auto row = static_cast<std::size_t>(y);
    const int lo = std::clamp(static_cast<int>(bands.lo[row]), first, last);
    const int hi = std::clamp(static_cast<int>(bands.hi[row]), lo, last);
    const bool first_row = y == valid_roi_.y;
    if (first_row) {
      add_rows(-1, y - half_, y + half_);
    } else {
      slide_rows(-1, -1, y + half_, y - half_ - 1);
    }
    // Disparities searched on the row above too move down a row; the others are summed
    // from scratch.
    const int slide_lo = first_row ? lo : std::max(lo, kept_lo_);
    const int slide_hi = first_row ? lo - 1 : std::min(hi, kept_hi_);
    if (slide_lo <= slide_hi) {
      slide_rows(slide_lo, slide_hi, y + half_, y - half_ - 1);
    }
    for (int d = lo; d <= hi; ++d) {
      if (d < slide_lo || d > slide_hi) {
        add_rows(d, y - half_, y + half_);
      }
    }
    kept_lo_ = lo;
    kept_hi_ = hi;
    match_row(lo, hi, disparity16.ptr<std::int16_t>(y));
  }
  if (speckle_window_px_ > 0) {
    cv::filterSpeckles(disparity16, invalid, speckle_window_px_, 16 * speckle_range_px_,
                       speckle_buffer_);
  }
}

}  // namespace stepguard
