#include "pipeline/stereo/area_reducer.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core/hal/intrin.hpp>

namespace stepguard {

// The loops below run on 128-bit registers where the build has them (SSE2 on x86-64).
// Debian's armhf baseline has no NEON, and there OpenCV emulates the registers with arrays
// in C++: 12.7 million ARM instructions per 640x480 pair where plain scalar code takes a
// fraction of that (scripts/board-instructions), so the scalar tails do all the work.
#if CV_SIMD128
constexpr bool kRegisters = true;
#else
constexpr bool kRegisters = false;
#endif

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
  const int k = input.width / output.width;
  if (k >= 1 && k <= 16 && input.width == k * output.width && input.height == k * output.height) {
    factor_ = k;
    block_rows_.assign(static_cast<std::size_t>(input.width), 0);
    if ((k & (k - 1)) == 0) {
      area_shift_ = 0;
      while ((1 << area_shift_) < k * k) {
        ++area_shift_;
      }
    }
  }
}

void AreaReducer::reduce_by_whole_factor(const cv::Mat& in, cv::Mat& out) {
  const int k = factor_;
  if (k == 1) {
    in.copyTo(out);
    return;
  }
  for (int y = 0; y < output_.height; ++y) {
    uchar* dst = out.ptr<uchar>(y);
    int x = 0;
    if (k == 2) {
      const uchar* top = in.ptr<uchar>(2 * y);
      const uchar* bottom = in.ptr<uchar>(2 * y + 1);
      const cv::v_uint16x8 two = cv::v_setall_u16(2);
      // 16 outputs from 32 inputs of each row: even and odd columns apart, widened.
      for (; kRegisters && x + 16 <= output_.width; x += 16) {
        cv::v_uint8x16 top_even, top_odd, bottom_even, bottom_odd;
        cv::v_load_deinterleave(top + 2 * x, top_even, top_odd);
        cv::v_load_deinterleave(bottom + 2 * x, bottom_even, bottom_odd);
        cv::v_uint16x8 te_lo, te_hi, to_lo, to_hi, be_lo, be_hi, bo_lo, bo_hi;
        cv::v_expand(top_even, te_lo, te_hi);
        cv::v_expand(top_odd, to_lo, to_hi);
        cv::v_expand(bottom_even, be_lo, be_hi);
        cv::v_expand(bottom_odd, bo_lo, bo_hi);
        const cv::v_uint16x8 lo = (te_lo + to_lo + be_lo + bo_lo + two) >> 2;
        const cv::v_uint16x8 hi = (te_hi + to_hi + be_hi + bo_hi + two) >> 2;
        cv::v_store(dst + x, cv::v_pack(lo, hi));
      }
      for (; x < output_.width; ++x) {
        const int sum = top[2 * x] + top[2 * x + 1] + bottom[2 * x] + bottom[2 * x + 1];
        dst[x] = static_cast<uchar>((sum + 2) >> 2);
      }
      continue;
    }
    // k rows summed column by column, 16 columns a step, then k columns at a time.
    std::uint16_t* rows = block_rows_.data();
    int i = 0;
    for (; kRegisters && i + 16 <= input_.width; i += 16) {
      cv::v_uint16x8 lo = cv::v_setzero_u16(), hi = cv::v_setzero_u16();
      for (int r = 0; r < k; ++r) {
        cv::v_uint16x8 a, b;
        cv::v_expand(cv::v_load(in.ptr<uchar>(k * y + r) + i), a, b);
        lo = cv::v_add_wrap(lo, a);
        hi = cv::v_add_wrap(hi, b);
      }
      cv::v_store(rows + i, lo);
      cv::v_store(rows + i + 8, hi);
    }
    for (; i < input_.width; ++i) {
      int sum = 0;
      for (int r = 0; r < k; ++r) {
        sum += in.ptr<uchar>(k * y + r)[i];
      }
      rows[i] = static_cast<std::uint16_t>(sum);
    }
    const int area = k * k;
    if (kRegisters && k == 4) {
      const cv::v_uint16x8 half = cv::v_setall_u16(8);
      for (; x + 16 <= output_.width; x += 16) {
        cv::v_uint16x8 a0, b0, c0, d0, a1, b1, c1, d1;
        cv::v_load_deinterleave(rows + 4 * x, a0, b0, c0, d0);
        cv::v_load_deinterleave(rows + 4 * x + 32, a1, b1, c1, d1);
        const cv::v_uint16x8 lo = (a0 + b0 + c0 + d0 + half) >> 4;
        const cv::v_uint16x8 hi = (a1 + b1 + c1 + d1 + half) >> 4;
        cv::v_store(dst + x, cv::v_pack(lo, hi));
      }
    }
    // A shift where k is a power of two: the same rounded mean, with no division per pixel.
    const int shift = area_shift_;
    for (; x < output_.width; ++x) {
      int sum = 0;
      for (int j = 0; j < k; ++j) {
        sum += block_rows_[static_cast<std::size_t>(k * x + j)];
      }
      dst[x] = static_cast<uchar>(shift >= 0 ? (sum + area / 2) >> shift : (sum + area / 2) / area);
    }
  }
}

void AreaReducer::reduce(const cv::Mat& in, cv::Mat& out) {
  CV_Assert(in.type() == CV_8UC1 && in.size() == input_);
  out.create(output_, CV_8UC1);
  if (factor_ > 0) {
    reduce_by_whole_factor(in, out);
    return;
  }
  for (int y = 0; y < output_.height; ++y) {
    const Taps& r = rows_[static_cast<std::size_t>(y)];
    std::fill(row_sum_.begin(), row_sum_.end(), 0.0F);
    for (int k = 0; k < r.count; ++k) {
      const float w = row_weights_[static_cast<std::size_t>(r.offset + k)];
      const uchar* src = in.ptr<uchar>(r.first + k);
      float* sum = row_sum_.data();
      const cv::v_float32x4 v_w = cv::v_setall_f32(w);
      int x = 0;
      // 16 pixels a step, widened in registers (v_load_expand_q's 4-byte load is an
      // unaligned int read that UBSan rightly flags in OpenCV 4.6's SSE2 header).
      for (; kRegisters && x + 16 <= input_.width; x += 16) {
        cv::v_uint16x8 lo, hi;
        cv::v_expand(cv::v_load(src + x), lo, hi);
        cv::v_uint32x4 q[4];
        cv::v_expand(lo, q[0], q[1]);
        cv::v_expand(hi, q[2], q[3]);
        for (int j = 0; j < 4; ++j) {
          const cv::v_float32x4 v = cv::v_cvt_f32(cv::v_reinterpret_as_s32(q[j]));
          float* s4 = sum + x + 4 * j;
          cv::v_store(s4, cv::v_muladd(v, v_w, cv::v_load(s4)));
        }
      }
      for (; x < input_.width; ++x) {
        sum[x] += w * src[x];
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
