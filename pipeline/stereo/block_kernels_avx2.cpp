// The block matcher's kernels in 256-bit AVX2, for x86-64 CPUs that have it: the same
// source as the 128-bit build with twice the lanes, chosen at run time. Only this file is
// compiled with -mavx2 (pipeline/CMakeLists.txt). Outside OpenCV's own build its headers
// take only SSE2 from the compiler, so the instruction sets are declared here, and the
// dispatch mode puts the intrinsics in a namespace of their own (cv::hal_AVX2).
#include <cstdint>

#include "pipeline/stereo/block_kernels.h"
#include "pipeline/stereo/block_kernels_builds.h"

#if defined(STEPGUARD_BUILD_AVX2)
#include <immintrin.h>
#define CV_SSE3 1
#define CV_SSSE3 1
#define CV_SSE4_1 1
#define CV_SSE4_2 1
#define CV_AVX 1
#define CV_AVX2 1
#include <opencv2/core/hal/intrin.hpp>

static_assert(CV_SIMD256, "the AVX2 build needs OpenCV's 256-bit intrinsics");

namespace stepguard {
namespace avx2_kernels {
namespace {
constexpr const char* kKernelsName = "AVX2";
#include "pipeline/stereo/block_kernels_impl.h"
}  // namespace
}  // namespace avx2_kernels

// Only the table's address: the CPU check runs in block_kernels.cpp, built for the
// baseline.
const BlockKernels* avx2_kernels_built() {
  return &avx2_kernels::kKernels;
}

}  // namespace stepguard
#else
namespace stepguard {

const BlockKernels* avx2_kernels_built() {
  return nullptr;
}

}  // namespace stepguard
#endif
