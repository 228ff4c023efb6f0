#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace stepguard {

// Elements (bytes of a pixel row, entries of a cost row) the kernels may load or store past
// a row's end: callers pad their rows by this much.
constexpr int kKernelPad = 32;

// The vector kernels of BlockMatcher, on plain rows of pixels and costs. They are built
// from one source (block_kernels_impl.h) in OpenCV's wide universal intrinsics: for the
// machine's 128-bit SIMD (SSE2 on x86-64; NEON on ARM, compiled with -mfpu=neon and used
// only when the CPU reports NEON, as Debian's armhf baseline does not promise it), for
// 256-bit AVX2 on x86-64 (used only when the CPU has it), and on OpenCV's portable C++
// emulation. All give the same bits; tests hold each to the scalar reference.
// One row's per-pixel results of the cost passes, and the rules that decide each pixel's
// disparity from them (BlockMatchRules, whose decide() this mirrors lane by lane). Arrays
// are indexed by column.
struct DecideRow {
  const std::int16_t* texture;      // summed |prefiltered - cap| over the window
  const std::int16_t* best_cost;    // least cost over the band
  const std::int16_t* best_d;       // where it lies
  const std::int16_t* second_cost;  // least cost more than one disparity from it
  const std::int16_t* cost_below;   // cost at best_d - 1 (any value where best_d is lo)
  const std::int16_t* cost_above;   // cost at best_d + 1 (any value where best_d is hi)
  const std::int16_t* right_d;      // the right pixel's best disparity; nullptr: no LR test
  int lo, hi;                       // the row's band
  int texture_threshold;
  int uniqueness_ratio;  // percent; 0: no test
  int lr_max_diff_px;
  std::int16_t invalid;
};

struct BlockKernels {
  const char* name;
  // StereoBM's x-Sobel prefilter of one row into out[1, width - 1), clipped to [-cap, cap]
  // and offset by cap; above and below are the neighbouring rows (replicated at borders).
  void (*prefilter_row)(const std::uint8_t* above, const std::uint8_t* row,
                        const std::uint8_t* below, int width, int cap, std::uint8_t* out);
  // sums[x] += |l[x] - r[x]| for x in [x_begin, x_end).
  void (*add_row)(const std::uint8_t* l, const std::uint8_t* r, std::uint16_t* sums, int x_begin,
                  int x_end);
  // For each of `count` disparities d = d_first + i, the column costs at sums + i *
  // sums_step move down a row: sums[x] += |l_in[x] - r_in[x - d]| - |l_out[x] - r_out[x -
  // d]| for x in [x_begin, x_end). One call a row for the whole band.
  void (*slide_band)(const std::uint8_t* l_in, const std::uint8_t* r_in, const std::uint8_t* l_out,
                     const std::uint8_t* r_out, int d_first, int count, std::uint16_t* sums,
                     std::ptrdiff_t sums_step, int x_begin, int x_end);
  // For each of `count` rows of column costs (sums + i * sums_step) and of window costs
  // (window + i * window_step): window[x] = sums[x - half] + ... + sums[x + half] for x in
  // [x_first, x_end), each from the one before by the column entering and the one leaving;
  // window[x_end, x_end + a register) = 32767 (no match).
  void (*window_band)(const std::uint16_t* sums, std::ptrdiff_t sums_step, int count, int x_first,
                      int x_end, int half, std::int16_t* window, std::ptrdiff_t window_step);
  // Over the rows of window costs for disparities lo..hi (row d at rows_at_lo + (d - lo) *
  // row_step), per column x in [x_first, x_end): the least cost, its disparity (the
  // smallest on ties), the least cost more than one disparity from it, and the costs at the
  // disparities either side of it (0 beyond the band).
  void (*best_over_band)(const std::int16_t* rows_at_lo, std::ptrdiff_t row_step, int lo, int hi,
                         int x_first, int x_end, std::int16_t* best_cost, std::int16_t* best_d,
                         std::int16_t* second_cost, std::int16_t* cost_below,
                         std::int16_t* cost_above);
  // The right image's best disparity per column xr in [xr_first, xr_end): the least of
  // the costs at left column xr + d.
  void (*right_best_over_band)(const std::int16_t* rows_at_lo, std::ptrdiff_t row_step, int lo,
                               int hi, int xr_first, int xr_end, std::int16_t* right_best_d);
  // out[x] = BlockMatchRules::decide(...) in 1/16 px for x in [x_first, x_end); out may be
  // written up to a register past x_end.
  void (*decide_row)(const DecideRow& row, int x_first, int x_end, std::int16_t* out);
};

// The portable kernels: correct on every CPU.
const BlockKernels& portable_block_kernels();

// The 128-bit SIMD kernels, or nullptr where they were not built or the CPU lacks the
// instructions (getauxval(AT_HWCAP) & HWCAP_NEON on ARM).
const BlockKernels* simd_block_kernels();

// The 256-bit AVX2 kernels, or nullptr where they were not built (not x86-64) or the CPU
// lacks AVX2.
const BlockKernels* avx2_block_kernels();

// The fastest kernels this CPU runs.
const BlockKernels& best_block_kernels();

// Every build of the kernels this CPU runs, portable first and best_block_kernels() last.
std::vector<const BlockKernels*> runnable_block_kernels();

}  // namespace stepguard
