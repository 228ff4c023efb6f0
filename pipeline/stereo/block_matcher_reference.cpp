// The scalar reference of BlockMatcher: every window summed directly, no running sums,
// no vectors. Tests compare the fast matcher against it bit for bit.
#include <algorithm>
#include <cstdint>
#include <limits>

#include "pipeline/stereo/block_matcher.h"

namespace stepguard {

void prefilter_xsobel_reference(const cv::Mat& image, int cap, cv::Mat& out) {
  out.create(image.size(), CV_8U);
  const int width = image.cols;
  for (int y = 0; y < image.rows; ++y) {
    const std::uint8_t* above = image.ptr<std::uint8_t>(std::max(y - 1, 0));
    const std::uint8_t* row = image.ptr<std::uint8_t>(y);
    const std::uint8_t* below = image.ptr<std::uint8_t>(std::min(y + 1, image.rows - 1));
    std::uint8_t* dst = out.ptr<std::uint8_t>(y);
    dst[0] = static_cast<std::uint8_t>(cap);
    dst[width - 1] = static_cast<std::uint8_t>(cap);
    for (int x = 1; x < width - 1; ++x) {
      const int g = 2 * (row[x + 1] - row[x - 1]) + (above[x + 1] - above[x - 1]) +
                    (below[x + 1] - below[x - 1]);
      dst[x] = static_cast<std::uint8_t>(std::clamp(g, -cap, cap) + cap);
    }
  }
}

void block_match_reference(const cv::Mat& left, const cv::Mat& right, const SearchBands& bands,
                           const MatcherParams& params, const DisparityRange& range,
                           cv::Mat& disparity16) {
  const BlockMatchRules rules{params.uniqueness_ratio, params.texture_threshold,
                              params.prefilter_cap, params.lr_max_diff_px};
  cv::Mat pre_left, pre_right;
  prefilter_xsobel_reference(left, params.prefilter_cap, pre_left);
  prefilter_xsobel_reference(right, params.prefilter_cap, pre_right);
  const int half = range.block_size_px / 2;
  const int first = range.min_disparity_px;
  const int last = range.max_disparity_px();
  const auto invalid = static_cast<std::int16_t>((first - 1) * 16);
  disparity16.create(left.size(), CV_16S);
  disparity16.setTo(invalid);
  const auto sad = [&](int x, int y, int d) {
    int sum = 0;
    for (int dy = -half; dy <= half; ++dy) {
      const std::uint8_t* l = pre_left.ptr<std::uint8_t>(y + dy);
      const std::uint8_t* r = pre_right.ptr<std::uint8_t>(y + dy);
      for (int dx = -half; dx <= half; ++dx) {
        sum += std::abs(l[x + dx] - r[x + dx - d]);
      }
    }
    return sum;
  };
  std::vector<int> costs(static_cast<std::size_t>(range.num_disparities));
  for (int y = half; y < left.rows - half; ++y) {
    const auto row = static_cast<std::size_t>(y);
    const int lo = std::clamp(static_cast<int>(bands.lo[row]), first, last);
    const int hi = std::clamp(static_cast<int>(bands.hi[row]), lo, last);
    for (int x = last + half; x < left.cols - half; ++x) {
      int texture = 0;
      for (int dy = -half; dy <= half; ++dy) {
        for (int dx = -half; dx <= half; ++dx) {
          texture += std::abs(pre_left.at<std::uint8_t>(y + dy, x + dx) - params.prefilter_cap);
        }
      }
      int best_d = lo;
      int best = std::numeric_limits<int>::max();
      for (int d = lo; d <= hi; ++d) {
        const int cost = sad(x, y, d);
        costs[static_cast<std::size_t>(d - first)] = cost;
        if (cost < best) {
          best = cost;
          best_d = d;
        }
      }
      int second = 32767;  // as the fast matcher's lanes start: no cost at all
      for (int d = lo; d <= hi; ++d) {
        if (d < best_d - 1 || d > best_d + 1) {
          second = std::min(second, costs[static_cast<std::size_t>(d - first)]);
        }
      }
      const auto cost_at = [&](int d) { return costs[static_cast<std::size_t>(d - first)]; };
      const int below = best_d > lo ? cost_at(best_d - 1) : 0;
      const int above = best_d < hi ? cost_at(best_d + 1) : 0;
      // The right pixel best_d points at, matched back over the same band, against the
      // left windows inside the matchable columns.
      const int xr = x - best_d;
      int right_d = lo;
      int right_best = std::numeric_limits<int>::max();
      for (int d = lo; d <= hi; ++d) {
        if (xr + d < last + half || xr + d >= left.cols - half) {
          continue;
        }
        const int cost = sad(xr + d, y, d);
        if (cost < right_best) {
          right_best = cost;
          right_d = d;
        }
      }
      disparity16.at<std::int16_t>(y, x) =
          rules.decide(texture, best, best_d, second, below, above, right_d, lo, hi, invalid);
    }
  }
}

}  // namespace stepguard
