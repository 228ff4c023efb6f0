#include "pipeline/hazards/height_tally.h"

// Where the build has no SIMD (Debian armhf), OpenCV's header brings its C++ emulation,
// which needs the limits and OpenCV's asserts.
#include <climits>

#include <opencv2/core/base.hpp>
#include <opencv2/core/utility.hpp>

#include <opencv2/core/hal/intrin.hpp>

namespace stepguard {

namespace {

// One pixel, scalar: the vector loop's tail, and the whole row without SIMD.
template <bool kBin>
inline void tally_pixel(int d16, int u, const RowHeightParams& p, RowTally& tally,
                        std::uint32_t* counts) {
  if (d16 < p.min_d16) {
    return;
  }
  ++tally.valid;
  const float height =
      (p.coefficient16 + p.slope16 * static_cast<float>(u)) / static_cast<float>(d16) + p.offset_m;
  if constexpr (kBin) {
    int bin = static_cast<int>(height * p.inverse_bin);
    bin = bin < 0 ? 0 : (bin > p.last_bin ? p.last_bin : bin);
    ++counts[bin];
  }
  if (height > p.t_g_m) {
    ++tally.below;
    tally.column_sum += u;
  }
}

template <bool kBin>
RowTally tally(const std::int16_t* row, int u_first, int u_end, const RowHeightParams& p,
               std::uint32_t* counts) {
  RowTally result;
  int u = u_first;
#if CV_SIMD
  constexpr int kLanes = cv::v_int32::nlanes;
  const cv::v_float32 v_coefficient = cv::vx_setall_f32(p.coefficient16);
  const cv::v_float32 v_slope = cv::vx_setall_f32(p.slope16);
  const cv::v_float32 v_offset = cv::vx_setall_f32(p.offset_m);
  const cv::v_float32 v_inverse_bin = cv::vx_setall_f32(p.inverse_bin);
  const cv::v_float32 v_t_g = cv::vx_setall_f32(p.t_g_m);
  const cv::v_int32 v_min_d16 = cv::vx_setall_s32(p.min_d16);
  const cv::v_int32 v_zero = cv::vx_setzero_s32();
  const cv::v_int32 v_last_bin = cv::vx_setall_s32(p.last_bin);
  const cv::v_int32 v_no_depth_bin = cv::vx_setall_s32(p.last_bin + 1);
  const cv::v_int32 v_lanes = cv::vx_setall_s32(kLanes);
  int lane_index[kLanes];
  for (int i = 0; i < kLanes; ++i) {
    lane_index[i] = i;
  }
  cv::v_int32 v_u = cv::vx_load(lane_index) + cv::vx_setall_s32(u);
  // Per-lane counts: a mask is -1, so subtracting it counts.
  cv::v_int32 valid = v_zero, below = v_zero, column_sum = v_zero;
  int bins[kLanes];
  for (; u + kLanes <= u_end; u += kLanes, v_u += v_lanes) {
    const cv::v_int32 d16 = cv::vx_load_expand(row + u);
    const cv::v_int32 has_depth = d16 >= v_min_d16;
    // Without depth the quotient may be infinite; those lanes are masked off below.
    const cv::v_float32 height =
        (v_coefficient + v_slope * cv::v_cvt_f32(v_u)) / cv::v_cvt_f32(d16) + v_offset;
    if constexpr (kBin) {
      const cv::v_int32 bin =
          cv::v_min(cv::v_max(cv::v_trunc(height * v_inverse_bin), v_zero), v_last_bin);
      cv::v_store(bins, cv::v_select(has_depth, bin, v_no_depth_bin));
      for (int i = 0; i < kLanes; ++i) {
        ++counts[bins[i]];
      }
    }
    const cv::v_int32 deeper = has_depth & cv::v_reinterpret_as_s32(height > v_t_g);
    valid -= has_depth;
    below -= deeper;
    column_sum += v_u & deeper;
  }
  result.valid = static_cast<std::uint32_t>(cv::v_reduce_sum(valid));
  result.below = static_cast<std::uint32_t>(cv::v_reduce_sum(below));
  result.column_sum = cv::v_reduce_sum(column_sum);
#endif
  for (; u < u_end; ++u) {
    tally_pixel<kBin>(row[u], u, p, result, counts);
  }
  return result;
}

}  // namespace

RowTally tally_row_heights(const std::int16_t* row, int u_first, int u_end,
                           const RowHeightParams& p, std::uint32_t* counts) {
  return counts != nullptr ? tally<true>(row, u_first, u_end, p, counts)
                           : tally<false>(row, u_first, u_end, p, counts);
}

}  // namespace stepguard
