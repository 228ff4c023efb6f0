#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace stepguard {

// Reduces an 8-bit image by pixel-area averaging (each output pixel is the mean of the
// input area it covers, as cv::resize with INTER_AREA computes it): the paper's way of
// making its lower resolutions (section 5.2). The weights are computed once for a pair of
// sizes; reduce() then allocates nothing, which cv::resize does not promise (it builds
// its tables on every call). When the input is a whole multiple of the output in both
// directions (640x480 to 320x240 or 160x120), each output pixel is the rounded mean of a
// k x k block, summed in integers (in 128-bit universal intrinsics where the build has
// such registers; in scalar code on the armhf baseline, whose registers OpenCV would
// emulate in C++) and divided by a shift when k is a power of two (the Cortex-A8 has no
// integer divider). That path costs about 1/40 of the weighted one (callgrind: 12.3
// million instructions per 640x480 pair before, see docs/performance.md).
class AreaReducer {
 public:
  AreaReducer(cv::Size input, cv::Size output);

  // in: CV_8UC1 of the input size; out is (re)created at the output size.
  void reduce(const cv::Mat& in, cv::Mat& out);

 private:
  // One output coordinate's input span: weights for input[first], input[first + 1], ...
  struct Taps {
    int first = 0;
    int count = 0;
    int offset = 0;  // into weights_
  };
  static std::vector<Taps> taps_for(int in, int out, std::vector<float>& weights);
  void reduce_by_whole_factor(const cv::Mat& in, cv::Mat& out);

  cv::Size input_;
  cv::Size output_;
  // The weights come first: the taps are built into them in the constructor's initialiser.
  std::vector<float> column_weights_;
  std::vector<float> row_weights_;
  std::vector<Taps> columns_;
  std::vector<Taps> rows_;
  std::vector<float> row_sum_;             // one input-width row of vertically weighted sums
  int factor_ = 0;                         // k when input = k x output exactly, else 0
  int area_shift_ = -1;                    // log2(k * k) when k is a power of two
  std::vector<std::uint16_t> block_rows_;  // one input-width row of k-row sums
};

}  // namespace stepguard
