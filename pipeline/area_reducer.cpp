#include "pipeline/area_reducer.h"

#include <algorithm>
#include <cmath>

namespace stepguard {

std::vector<AreaReducer::Taps> AreaReducer::taps_for(int in, int out, std::vector<float>& weights) {
  std::vector<Taps> taps(static_cast<std::size_t>(out));
  const double scale = static_cast<double>(in) / out;
  for (int o = 0; o < out; ++o) {
    // Output pixel o covers the input interval [o * scale, (o + 1) * scale).
    const double begin = o * scale;
    const double end = std::min(static_cast<double>(in), (o + 1) * scale);
    Taps& t = taps[static_cast<std::size_t>(o)];
    t.first = static_cast<int>(std::floor(begin));
    t.offset = static_cast<int>(weights.size());
    for (int i = t.first; i < in && i < end; ++i) {
      const double overlap = std::min(end, i + 1.0) - std::max(begin, static_cast<double>(i));
      if (overlap > 1e-9) {
        weights.push_back(static_cast<float>(overlap / scale));
        ++t.count;
      } else if (t.count == 0) {
        ++t.first;
      }
    }
  }
  return taps;
}

AreaReducer::AreaReducer(cv::Size input, cv::Size output)
    : input_(input),
      output_(output),
      columns_(taps_for(input.width, output.width, column_weights_)),
      rows_(taps_for(input.height, output.height, row_weights_)),
      row_sum_(static_cast<std::size_t>(input.width)) {
  CV_Assert(output.width <= input.width && output.height <= input.height);
}

void AreaReducer::reduce(const cv::Mat& in, cv::Mat& out) {
  CV_Assert(in.type() == CV_8UC1 && in.size() == input_);
  out.create(output_, CV_8UC1);
  for (int y = 0; y < output_.height; ++y) {
    const Taps& r = rows_[static_cast<std::size_t>(y)];
    std::fill(row_sum_.begin(), row_sum_.end(), 0.0F);
    for (int k = 0; k < r.count; ++k) {
      const float w = row_weights_[static_cast<std::size_t>(r.offset + k)];
      const uchar* src = in.ptr<uchar>(r.first + k);
      for (int x = 0; x < input_.width; ++x) {
        row_sum_[static_cast<std::size_t>(x)] += w * src[x];
      }
    }
    uchar* dst = out.ptr<uchar>(y);
    for (int x = 0; x < output_.width; ++x) {
      const Taps& c = columns_[static_cast<std::size_t>(x)];
      float sum = 0.0F;
      for (int k = 0; k < c.count; ++k) {
        sum += column_weights_[static_cast<std::size_t>(c.offset + k)] *
               row_sum_[static_cast<std::size_t>(c.first + k)];
      }
      dst[x] = cv::saturate_cast<uchar>(sum);
    }
  }
}

}  // namespace stepguard
