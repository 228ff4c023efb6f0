#include "pipeline/stereo/coarse_guard.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace stepguard {

CoarseGuard::CoarseGuard(const MatcherParams& params, const DisparityRange& range, cv::Size size) {
  for (const int factor : {4, 2}) {
    const cv::Size coarse(size.width / factor, size.height / factor);
    DisparityRange r;
    r.min_disparity_px = range.min_disparity_px / factor;
    r.num_disparities = (range.max_disparity_px() + factor - 1) / factor - r.min_disparity_px + 1;
    r.block_size_px = 5;  // the least window StereoBM allows; 20 px of the working image at 4
    try {
      MatcherParams coarse_params = params;
      coarse_params.speckle_window_px = 0;
      coarse_params.lr_max_diff_px = 1;  // a wrong coarse disparity must not override
      matcher_ = std::make_unique<BlockMatcher>(coarse_params, r, coarse);
    } catch (const std::invalid_argument&) {
      continue;  // too few columns at this factor
    }
    factor_ = factor;
    fine_min_px_ = range.min_disparity_px;
    coarse_range_ = r;
    reducer_ = std::make_unique<AreaReducer>(size, coarse);
    coarse_bands_.set_full(r, coarse.height);
    coarse_left_.create(coarse, CV_8U);
    coarse_right_.create(coarse, CV_8U);
    coarse16_.create(coarse, CV_16S);
    return;
  }
}

CoarseGuard::~CoarseGuard() = default;

void CoarseGuard::match(const cv::Mat& left, const cv::Mat& right) {
  if (!matcher_) {
    return;
  }
  reducer_->reduce(left, coarse_left_);
  reducer_->reduce(right, coarse_right_);
  matcher_->compute(coarse_left_, coarse_right_, coarse_bands_, coarse16_);
}

void CoarseGuard::widen(const cv::Rect& roi, SearchBands& bands) const {
  if (!matcher_) {
    return;
  }
  const int valid16 = coarse_range_.min_disparity_px * 16;
  const int last_column = coarse16_.cols - 1;
  const int first_column = std::min(roi.x / factor_, last_column);
  const int end_column = std::min((roi.x + roi.width - 1) / factor_, last_column) + 1;
  const int fine_min16 = fine_min_px_ * 16;
  // Coarse row by coarse row: its fine rows share what it saw. The last one also covers
  // the rows past the coarse image's height, as in apply().
  const int last_row = coarse16_.rows - 1;
  const int roi_end = roi.y + roi.height;
  for (int cy = std::min(roi.y / factor_, last_row); cy <= last_row; ++cy) {
    const int y_first = std::max(cy * factor_, roi.y);
    const int y_end = cy == last_row ? roi_end : std::min(cy * factor_ + factor_, roi_end);
    if (y_first >= y_end) {
      break;
    }
    // The row's band nearest the coarse one's deeper points: the lowest lo of its fine rows.
    int lo = bands.lo[static_cast<std::size_t>(y_first)];
    for (int y = y_first + 1; y < y_end; ++y) {
      lo = std::min(lo, static_cast<int>(bands.lo[static_cast<std::size_t>(y)]));
    }
    // Any point below the band: one within the coarse precision of its edge too, which
    // apply() would not override, and the fine search could not reach.
    const int below16 = lo * 16;
    // The kDropPixels deepest (smallest disparity) below the band, kept sorted.
    std::array<int, kDropPixels> deepest{};
    int found = 0;
    const std::int16_t* coarse = coarse16_.ptr<std::int16_t>(cy);
    for (int cx = first_column; cx < end_column; ++cx) {
      const int c16 = coarse[cx];
      const int scaled16 = c16 * factor_;
      if (c16 < valid16 || scaled16 >= below16 || scaled16 < fine_min16) {
        continue;
      }
      int i = std::min(found, kDropPixels - 1);
      if (found >= kDropPixels && scaled16 >= deepest[static_cast<std::size_t>(i)]) {
        ++found;
        continue;
      }
      for (; i > 0 && deepest[static_cast<std::size_t>(i - 1)] > scaled16; --i) {
        deepest[static_cast<std::size_t>(i)] = deepest[static_cast<std::size_t>(i - 1)];
      }
      deepest[static_cast<std::size_t>(i)] = scaled16;
      ++found;
    }
    if (found < kDropPixels) {
      continue;
    }
    // Floor division: the coarse disparity's pixel, then its precision below it.
    const int new_lo = std::max((deepest[kDropPixels - 1] >> 4) - factor_, fine_min_px_);
    for (int y = y_first; y < y_end; ++y) {
      auto& row_lo = bands.lo[static_cast<std::size_t>(y)];
      row_lo = static_cast<std::int16_t>(std::min(static_cast<int>(row_lo), new_lo));
    }
  }
}

void CoarseGuard::apply(const SearchBands& bands, const cv::Rect& roi, cv::Mat& disparity16) const {
  if (!matcher_) {
    return;
  }
  const int valid16 = coarse_range_.min_disparity_px * 16;
  const int margin = factor_;
  const int x_end = roi.x + roi.width;
  const int last_column = coarse16_.cols - 1;
  const int first_column = std::min(roi.x / factor_, last_column);
  const int end_column = std::min((x_end - 1) / factor_, last_column) + 1;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const auto row = static_cast<std::size_t>(y);
    const int lo16 = (bands.lo[row] - margin) * 16;
    const int hi16 = (bands.hi[row] + margin) * 16;
    const std::int16_t* coarse =
        coarse16_.ptr<std::int16_t>(std::min(y / factor_, coarse16_.rows - 1));
    std::int16_t* fine = disparity16.ptr<std::int16_t>(y);
    // Coarse pixel by coarse pixel: most lie inside the band, and are passed over at once.
    for (int cx = first_column; cx < end_column; ++cx) {
      const int c16 = coarse[cx];
      const int scaled16 = c16 * factor_;
      if (c16 < valid16 || (scaled16 >= lo16 && scaled16 <= hi16)) {
        continue;
      }
      // The fine columns this coarse pixel covers; the last one also covers the columns
      // past the coarse image's width.
      const int x_first = std::max(cx * factor_, roi.x);
      const int x_last = cx == last_column ? x_end : std::min(cx * factor_ + factor_, x_end);
      std::fill(fine + x_first, fine + x_last, static_cast<std::int16_t>(scaled16));
    }
  }
}

}  // namespace stepguard
