#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/stereo/block_kernels.h"
#include "pipeline/stereo/disparity_range.h"
#include "pipeline/stereo/matcher_params.h"
#include "pipeline/stereo/search_bands.h"

namespace stepguard {

// The decisions a block matcher makes about one pixel once its SAD costs are known. The
// scalar reference calls decide(); the kernels' decide_row (block_kernels.h) mirrors it
// lane by lane, and BlockMatcher.EqualsTheScalarReferenceBitForBit holds the two equal.
struct BlockMatchRules {
  int uniqueness_ratio = 10;   // percent; 0 turns the test off
  int texture_threshold = 10;  // minimum summed |prefiltered - cap| in the window
  int prefilter_cap = 31;
  int lr_max_diff_px = 1;  // left-right consistency; negative turns the test off

  // The disparity in 1/16 px for a best cost at best_d of a band [lo, hi], with the costs
  // of its neighbours; `second` is the least cost more than one disparity from best_d, and
  // right_best_d the best disparity of the right image's pixel that best_d points at.
  // Returns `invalid` where the window has too little texture, the best is not unique, or
  // the right image's pixel does not match back.
  // An inner best is refined by the equiangular (V-shaped) fit that suits SAD costs;
  // a best on the band's edge stays whole: the match lies at least that far.
  std::int16_t decide(int texture, int best_cost, int best_d, int second_cost, int cost_below,
                      int cost_above, int right_best_d, int lo, int hi,
                      std::int16_t invalid) const {
    if (texture < texture_threshold) {
      return invalid;
    }
    // Uniqueness as StereoBM defines it: no disparity more than one away from the best
    // may cost within uniqueness_ratio percent of it.
    if (uniqueness_ratio > 0 && second_cost <= best_cost + best_cost * uniqueness_ratio / 100) {
      return invalid;
    }
    if (lr_max_diff_px >= 0 &&
        (right_best_d - best_d > lr_max_diff_px || best_d - right_best_d > lr_max_diff_px)) {
      return invalid;
    }
    int offset16 = 0;
    if (best_d > lo && best_d < hi) {
      // Equiangular fit: two lines of equal and opposite slope through the three costs;
      // the steeper side sets the slope k, and the vertex lies (below - above) / 2k from
      // the best. Rounded to 1/16 px, half up.
      const int k = (cost_below > cost_above ? cost_below : cost_above) - best_cost;
      if (k > 0) {
        const int numerator = 16 * (cost_below - cost_above) + k;
        const int q = numerator / (2 * k);
        offset16 = (numerator % (2 * k) != 0 && numerator < 0) ? q - 1 : q;
      }
    }
    return static_cast<std::int16_t>(best_d * 16 + offset16);
  }
};

// Konolige's SAD block matcher (descending-stairs-low-power-stereo.txt section 3.3, as
// OpenCV's StereoBM implements it: x-Sobel prefilter clipped at prefilter_cap, SAD over
// a square window, texture and uniqueness tests, sub-pixel fit), searching each row only
// over the disparities its SearchBands give. A point whose true disparity lies beyond a
// row's band has no true match inside it, and its best in-band cost is noise: the
// left-right test, which the same costs answer for free (the right pixel x - d has cost
// C(x, d)), turns most such pixels invalid instead of leaving them at a random height,
// and keeps the ones on the band's edge, which is where a cost that falls toward the true
// match ends. Costs are kept per disparity as column sums
// updated by one row in and one row out, so a row costs two absolute differences per
// pixel and disparity, plus the window's horizontal sum as a difference of running sums
// (constant cost whatever the window); all of it in 128-bit universal intrinsics (SSE2
// here, NEON on the Cortex-A8), with window costs in signed 16-bit lanes because SSE2 has
// signed compare and min only (window x window x 2 cap must stay below 32767). Every buffer is
// sized at construction: compute() does not allocate.
class BlockMatcher {
 public:
  // kernels: the vector kernels to run; nullptr = the fastest this CPU has.
  BlockMatcher(const MatcherParams& params, const DisparityRange& range, cv::Size size,
               const BlockKernels* kernels = nullptr);

  // CV_8U left and right at the constructed size in, CV_16S disparity in 1/16 px out;
  // pixels without a confident match, and those outside valid_roi(), hold
  // (min_disparity - 1) * 16, as StereoBM's do.
  void compute(const cv::Mat& left, const cv::Mat& right, const SearchBands& bands,
               cv::Mat& disparity16);

  const cv::Rect& valid_roi() const { return valid_roi_; }
  const BlockMatchRules& rules() const { return rules_; }
  const BlockKernels& kernels() const { return kernels_; }

 private:
  void prefilter(const cv::Mat& image, std::uint8_t* out) const;
  std::uint16_t* column(int d);
  std::int16_t* window_row(int d);
  void add_rows(int d, int y_first, int y_last);
  void slide_rows(int d_first, int d_last, int y_in, int y_out);
  void match_row(int lo, int hi, std::int16_t* out);

  const BlockKernels& kernels_;
  BlockMatchRules rules_;
  DisparityRange range_;
  cv::Size size_;
  cv::Rect valid_roi_;
  int half_;
  int stride_;         // padded row length of images and column costs: vector loads may
                       // run past the width
  int window_margin_;  // columns of "no match" kept each side of a row of window costs
  int window_stride_;
  int speckle_window_px_;
  int speckle_range_px_;
  std::vector<std::uint8_t> left_, right_;   // prefiltered images
  std::vector<std::uint8_t> cap_row_;        // a row of prefilter_cap: texture is |left - cap|
  std::vector<std::uint16_t> column_costs_;  // per disparity: SAD down the window's column
  std::vector<std::int16_t> window_costs_;   // per disparity: SAD of the window, this row
  std::vector<std::uint16_t> column_texture_;
  std::vector<std::int16_t> window_texture_;
  std::vector<std::int16_t> best_cost_, best_d_, second_cost_;
  std::vector<std::int16_t> right_best_d_;                       // by right-image column
  std::vector<std::int16_t> cost_below_, cost_above_, right_d_;  // beside best_d, and back
  std::vector<std::int16_t> decided_;                            // one row of disparities
  int kept_lo_ = 0, kept_hi_ = -1;  // disparities whose column costs are current
  cv::Mat speckle_buffer_;
};

// The scalar reference of BlockMatcher: the same prefilter and rules, each window's SAD
// summed directly. Slow; tests hold BlockMatcher to it bit for bit.
void block_match_reference(const cv::Mat& left, const cv::Mat& right, const SearchBands& bands,
                           const MatcherParams& params, const DisparityRange& range,
                           cv::Mat& disparity16);

// StereoBM's x-Sobel prefilter, scalar: 2 (I(x+1) - I(x-1)) on the row plus the same
// difference on the rows above and below (replicated at the top and bottom), clipped to
// [-cap, cap] and offset by cap; the first and last columns hold cap.
void prefilter_xsobel_reference(const cv::Mat& image, int cap, cv::Mat& out);

}  // namespace stepguard
