// The kernels of block_kernels.h, written once in OpenCV's wide universal intrinsics
// (cv::v_int16 and vx_*: the widest registers the including file is compiled for).
// Included by block_kernels_simd.cpp (128-bit native SIMD), block_kernels_avx2.cpp
// (256-bit) and block_kernels_portable.cpp (with CV_FORCE_SIMD128_CPP: OpenCV's C++
// emulation), each in a namespace of its own so the builds never meet at link time. Not a
// header for anything else: it has no guard and defines functions in whatever namespace
// includes it. It uses no std:: template either: an instance emitted here, compiled for
// AVX2, could be the one the linker keeps for the baseline code.
//
// Costs are kept in signed 16-bit lanes because SSE2 has signed compare and min only; the
// matcher keeps every window cost below 32767.

constexpr int kLanes16 = cv::v_int16::nlanes;  // 16-bit lanes of a register
constexpr int kLanes8 = cv::v_uint8::nlanes;   // 8-bit lanes
constexpr std::int16_t kNoCost = 32767;
static_assert(kLanes8 <= kKernelPad, "rows are padded for a register of bytes past their end");

inline int clamp_to(int value, int low, int high) {
  return value < low ? low : (value > high ? high : value);
}

void prefilter_row(const std::uint8_t* above, const std::uint8_t* row, const std::uint8_t* below,
                   int width, int cap, std::uint8_t* out) {
  const cv::v_int16 v_cap = cv::vx_setall_s16(static_cast<short>(cap));
  const cv::v_int16 v_neg_cap = cv::vx_setall_s16(static_cast<short>(-cap));
  int x = 1;
  // A register of pixels a step: the loads reach x + kLanes16 < width.
  for (; x + kLanes16 < width; x += kLanes16) {
    const auto diff = [x](const std::uint8_t* r) {
      const cv::v_int16 right = cv::v_reinterpret_as_s16(cv::vx_load_expand(r + x + 1));
      const cv::v_int16 left = cv::v_reinterpret_as_s16(cv::vx_load_expand(r + x - 1));
      return right - left;
    };
    const cv::v_int16 centre = diff(row);
    cv::v_int16 g = centre + centre + diff(above) + diff(below);
    g = cv::v_min(cv::v_max(g, v_neg_cap), v_cap) + v_cap;
    cv::v_pack_u_store(out + x, g);
  }
  for (; x < width - 1; ++x) {
    const int g = 2 * (row[x + 1] - row[x - 1]) + (above[x + 1] - above[x - 1]) +
                  (below[x + 1] - below[x - 1]);
    out[x] = static_cast<std::uint8_t>(clamp_to(g, -cap, cap) + cap);
  }
}

void add_row(const std::uint8_t* l, const std::uint8_t* r, std::uint16_t* sums, int x_begin,
             int x_end) {
  for (int x = x_begin; x < x_end; x += kLanes8) {
    cv::v_uint16 ad_lo, ad_hi;
    cv::v_expand(cv::v_absdiff(cv::vx_load(l + x), cv::vx_load(r + x)), ad_lo, ad_hi);
    cv::v_store(sums + x, cv::v_add_wrap(cv::vx_load(sums + x), ad_lo));
    cv::v_store(sums + x + kLanes16, cv::v_add_wrap(cv::vx_load(sums + x + kLanes16), ad_hi));
  }
}

inline void slide_row(const std::uint8_t* l_in, const std::uint8_t* r_in, const std::uint8_t* l_out,
                      const std::uint8_t* r_out, std::uint16_t* sums, int x_begin, int x_end) {
  for (int x = x_begin; x < x_end; x += kLanes8) {
    cv::v_uint16 in_lo, in_hi, out_lo, out_hi;
    cv::v_expand(cv::v_absdiff(cv::vx_load(l_in + x), cv::vx_load(r_in + x)), in_lo, in_hi);
    cv::v_expand(cv::v_absdiff(cv::vx_load(l_out + x), cv::vx_load(r_out + x)), out_lo, out_hi);
    const cv::v_uint16 c_lo = cv::vx_load(sums + x);
    const cv::v_uint16 c_hi = cv::vx_load(sums + x + kLanes16);
    cv::v_store(sums + x, cv::v_sub_wrap(cv::v_add_wrap(c_lo, in_lo), out_lo));
    cv::v_store(sums + x + kLanes16, cv::v_sub_wrap(cv::v_add_wrap(c_hi, in_hi), out_hi));
  }
}

// The running sum of a vector's lanes: lane i becomes a[0] + ... + a[i]. Wrapping: only
// differences are used.
inline cv::v_int16 running_sum(cv::v_int16 a) {
  a = cv::v_add_wrap(a, cv::v_rotate_left<1>(a));
  a = cv::v_add_wrap(a, cv::v_rotate_left<2>(a));
  a = cv::v_add_wrap(a, cv::v_rotate_left<4>(a));
  if constexpr (kLanes16 > 8) {
    a = cv::v_add_wrap(a, cv::v_rotate_left<8>(a));
  }
  static_assert(kLanes16 <= 16, "the running sum covers 16 lanes at most");
  return a;
}

inline int first_window(const std::int16_t* c, int x, int half) {
  int sum = 0;
  for (int k = x - half; k <= x + half; ++k) {
    sum += c[k];
  }
  return sum;
}

// window(x) = window(x - 1) + c(x + half) - c(x - half - 1): the first window summed
// directly, each next register of them the running sum of those differences plus the
// window before it. The carry from one register to the next is a single add: the running
// sum and the broadcast of its last lane (a round trip through a general register) do not
// wait for it, so registers overlap instead of queueing behind the broadcast.
inline void window_sums(const std::int16_t* c, int x_first, int x_end, int half, std::int16_t* w) {
  const int first = first_window(c, x_first, half);
  w[x_first] = static_cast<std::int16_t>(first);
  cv::v_int16 carry = cv::vx_setall_s16(static_cast<short>(first));
  for (int x = x_first + 1; x < x_end; x += kLanes16) {
    const cv::v_int16 step =
        cv::v_sub_wrap(cv::vx_load(c + x + half), cv::vx_load(c + x - half - 1));
    const cv::v_int16 partial = running_sum(step);
    cv::v_store(w + x, cv::v_add_wrap(partial, carry));
    carry = cv::v_add_wrap(carry, cv::vx_setall_s16(cv::v_extract_n<kLanes16 - 1>(partial)));
  }
  cv::v_store(w + x_end, cv::vx_setall_s16(kNoCost));
}

void slide_band(const std::uint8_t* l_in, const std::uint8_t* r_in, const std::uint8_t* l_out,
                const std::uint8_t* r_out, int d_first, int count, std::uint16_t* sums,
                std::ptrdiff_t sums_step, int x_begin, int x_end) {
  for (int i = 0; i < count; ++i) {
    const int d = d_first + i;
    slide_row(l_in, r_in - d, l_out, r_out - d, sums + i * sums_step, x_begin, x_end);
  }
}

void window_band(const std::uint16_t* sums, std::ptrdiff_t sums_step, int count, int x_first,
                 int x_end, int half, std::int16_t* window, std::ptrdiff_t window_step) {
  const auto* c = reinterpret_cast<const std::int16_t*>(sums);
  for (int i = 0; i < count; ++i) {
    window_sums(c + i * sums_step, x_first, x_end, half, window + i * window_step);
  }
}

// The least of the costs at costs, costs + step, ... for disparities lo..hi, and the
// disparity where it lies (the smallest on ties), a register of columns at once.
inline void argmin_over_band(const std::int16_t* costs, std::ptrdiff_t step, int lo, int hi,
                             cv::v_int16& best, cv::v_int16& where) {
  const cv::v_int16 v_one = cv::vx_setall_s16(1);
  cv::v_int16 v_d = cv::vx_setall_s16(static_cast<short>(lo));
  best = cv::vx_setall_s16(kNoCost);
  where = v_d;
  for (int d = lo; d <= hi; ++d, costs += step) {
    const cv::v_int16 cost = cv::vx_load(costs);
    where = cv::v_select(cost < best, v_d, where);
    best = cv::v_min(cost, best);
    v_d = cv::v_add_wrap(v_d, v_one);
  }
}

void best_over_band(const std::int16_t* rows_at_lo, std::ptrdiff_t row_step, int lo, int hi,
                    int x_first, int x_end, std::int16_t* best_cost, std::int16_t* best_d,
                    std::int16_t* second_cost, std::int16_t* cost_below, std::int16_t* cost_above) {
  const cv::v_int16 v_no_cost = cv::vx_setall_s16(kNoCost);
  const cv::v_int16 v_one = cv::vx_setall_s16(1);
  const cv::v_int16 v_lo = cv::vx_setall_s16(static_cast<short>(lo));
  // Per register of pixels: the least cost over the band and where it lies, then the
  // least cost more than one disparity from it and the costs on either side of it. The
  // band's costs for those pixels stay in L1 between the two loops.
  for (int x = x_first; x < x_end; x += kLanes16) {
    cv::v_int16 best, where;
    argmin_over_band(rows_at_lo + x, row_step, lo, hi, best, where);
    cv::v_store(best_cost + x, best);
    cv::v_store(best_d + x, where);
    cv::v_int16 least = v_no_cost;
    cv::v_int16 below = cv::vx_setzero_s16();
    cv::v_int16 above = below;
    const cv::v_int16 below_best = cv::v_sub_wrap(where, v_one);
    const cv::v_int16 above_best = cv::v_add_wrap(where, v_one);
    cv::v_int16 v_d = v_lo;
    const std::int16_t* costs = rows_at_lo + x;
    for (int d = lo; d <= hi; ++d, costs += row_step) {
      const cv::v_int16 cost = cv::vx_load(costs);
      const cv::v_int16 apart = (v_d < below_best) | (v_d > above_best);
      least = cv::v_min(least, cv::v_select(apart, cost, v_no_cost));
      below = cv::v_select(v_d == below_best, cost, below);
      above = cv::v_select(v_d == above_best, cost, above);
      v_d = cv::v_add_wrap(v_d, v_one);
    }
    cv::v_store(second_cost + x, least);
    cv::v_store(cost_below + x, below);
    cv::v_store(cost_above + x, above);
  }
}

void right_best_over_band(const std::int16_t* rows_at_lo, std::ptrdiff_t row_step, int lo, int hi,
                          int xr_first, int xr_end, std::int16_t* right_best_d) {
  // The right window at xr is the left one at xr + d: one more column per disparity.
  for (int xr = xr_first; xr < xr_end; xr += kLanes16) {
    cv::v_int16 best, where;
    argmin_over_band(rows_at_lo + xr + lo, row_step + 1, lo, hi, best, where);
    cv::v_store(right_best_d + xr, where);
  }
}

void decide_row(const DecideRow& row, int x_first, int x_end, std::int16_t* out) {
  const cv::v_int16 v_threshold = cv::vx_setall_s16(static_cast<short>(row.texture_threshold));
  const cv::v_int16 v_lo = cv::vx_setall_s16(static_cast<short>(row.lo));
  const cv::v_int16 v_hi = cv::vx_setall_s16(static_cast<short>(row.hi));
  const cv::v_int16 v_ratio = cv::vx_setall_s16(static_cast<short>(row.uniqueness_ratio));
  const cv::v_int16 v_hundred = cv::vx_setall_s16(100);
  const cv::v_uint16 v_lr = cv::vx_setall_u16(static_cast<ushort>(row.lr_max_diff_px));
  const cv::v_int16 v_invalid = cv::vx_setall_s16(row.invalid);
  const cv::v_int16 v_zero = cv::vx_setzero_s16();
  const cv::v_int32 v_one32 = cv::vx_setall_s32(1);
  for (int x = x_first; x < x_end; x += kLanes16) {
    const cv::v_int16 best = cv::vx_load(row.best_cost + x);
    const cv::v_int16 d = cv::vx_load(row.best_d + x);
    cv::v_int16 bad = cv::vx_load(row.texture + x) < v_threshold;
    if (row.uniqueness_ratio > 0) {
      // second <= best + best * ratio / 100 (integer division) is, for integers,
      // 100 (second - best) <= best * ratio: no division.
      cv::v_int32 apart_lo, apart_hi, allowed_lo, allowed_hi;
      cv::v_mul_expand(cv::v_sub_wrap(cv::vx_load(row.second_cost + x), best), v_hundred, apart_lo,
                       apart_hi);
      cv::v_mul_expand(best, v_ratio, allowed_lo, allowed_hi);
      bad = bad | cv::v_pack(apart_lo <= allowed_lo, apart_hi <= allowed_hi);
    }
    if (row.right_d != nullptr) {
      bad = bad | cv::v_reinterpret_as_s16(cv::v_absdiff(cv::vx_load(row.right_d + x), d) > v_lr);
    }
    // The equiangular fit: offset = floor((16 (below - above) + k) / 2k), k the steeper
    // side. The float quotient is within one of it everywhere (exact with SSE2 and AVX2;
    // ARMv7 NEON has no division, and OpenCV refines a reciprocal estimate, found a whole
    // number off on Tsukuba under qemu's Cortex-A8), and one step of integer arithmetic
    // puts it right: the floor q is the q with q 2k <= numerator < (q + 1) 2k.
    const cv::v_int16 below = cv::vx_load(row.cost_below + x);
    const cv::v_int16 above = cv::vx_load(row.cost_above + x);
    const cv::v_int16 k = cv::v_sub_wrap(cv::v_max(below, above), best);
    const cv::v_int16 fitted = (d > v_lo) & (d < v_hi) & (k > v_zero);
    cv::v_int32 below_lo, below_hi, above_lo, above_hi, k_lo, k_hi;
    cv::v_expand(below, below_lo, below_hi);
    cv::v_expand(above, above_lo, above_hi);
    cv::v_expand(k, k_lo, k_hi);
    const auto offset = [&v_one32](const cv::v_int32& b, const cv::v_int32& a,
                                   const cv::v_int32& slope) {
      const cv::v_int32 numerator = cv::v_shl<4>(b - a) + slope;
      const cv::v_int32 twice = cv::v_max(slope + slope, v_one32);  // k <= 0 is masked off
      const cv::v_int32 q = cv::v_floor(cv::v_cvt_f32(numerator) / cv::v_cvt_f32(twice));
      const cv::v_int32 product = q * twice;
      // A true mask is -1: adding it steps down, subtracting it steps up.
      return q + (product > numerator) - (product + twice <= numerator);
    };
    const cv::v_int16 offset16 =
        cv::v_pack(offset(below_lo, above_lo, k_lo), offset(below_hi, above_hi, k_hi)) & fitted;
    cv::v_store(out + x, cv::v_select(bad, v_invalid, cv::v_add_wrap(cv::v_shl<4>(d), offset16)));
  }
}

const BlockKernels kKernels{kKernelsName,          &prefilter_row, &add_row,
                            &slide_band,           &window_band,   &best_over_band,
                            &right_best_over_band, &decide_row};
