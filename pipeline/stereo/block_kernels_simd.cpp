// The block matcher's kernels in the machine's 128-bit SIMD: SSE2 on x86-64 (always
// there), NEON on 32-bit ARM, where this file is compiled with -mfpu=neon (see
// pipeline/CMakeLists.txt). The file holds the kernels and nothing that runs before the
// CPU check: that is block_kernels.cpp's, built for the baseline, since code compiled
// here may use NEON registers anywhere.
#include <cstdint>

#include <opencv2/core/hal/intrin.hpp>

#include "pipeline/stereo/block_kernels.h"
#include "pipeline/stereo/block_kernels_builds.h"

namespace stepguard {

#if CV_SIMD128
namespace simd_kernels {
namespace {
#if CV_NEON
constexpr const char* kKernelsName = "NEON";
#else
constexpr const char* kKernelsName = "SSE2";
#endif
#include "pipeline/stereo/block_kernels_impl.h"
}  // namespace
}  // namespace simd_kernels

const BlockKernels* simd128_kernels_built() {
  return &simd_kernels::kKernels;
}
#else
const BlockKernels* simd128_kernels_built() {
  return nullptr;
}
#endif

}  // namespace stepguard
