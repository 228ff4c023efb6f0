// The block matcher's kernels in 256-bit AVX2, for x86-64 CPUs that have it: the same
// source as the 128-bit build with twice the lanes, chosen at run time. Only this file is
// compiled with -mavx2 (pipeline/CMakeLists.txt). Outside OpenCV's own build its headers
// take only SSE2 from the compiler, so the instruction sets are declared here, and the
// dispatch mode puts the intrinsics in a namespace of their own (cv::hal_AVX2).
#include <cstdint>

#include "pipeline/block_kernels.h"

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
#include "pipeline/block_kernels_impl.h"
}  // namespace
}  // namespace avx2_kernels

const BlockKernels* avx2_block_kernels() {
  // libgcc's check includes the OS saving the 256-bit registers (XCR0).
  return __builtin_cpu_supports("avx2") ? &avx2_kernels::kKernels : nullptr;
}

}  // namespace stepguard
#else
namespace stepguard {

const BlockKernels* avx2_block_kernels() {
  return nullptr;
}

}  // namespace stepguard
#endif
