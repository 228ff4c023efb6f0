// The block matcher's kernels on OpenCV's portable C++ emulation of its universal
// intrinsics: what an ARM core without NEON runs, and on x86 a second build of the same
// source that the tests compare with the SIMD one.
#define CV_FORCE_SIMD128_CPP 1

#include <cstdint>

// The emulation asserts with these.
#include <opencv2/core/base.hpp>
#include <opencv2/core/utility.hpp>

#include <opencv2/core/hal/intrin.hpp>

#include "pipeline/stereo/block_kernels.h"

namespace stepguard {
namespace portable_kernels {
namespace {
constexpr const char* kKernelsName = "portable C++";
#include "pipeline/stereo/block_kernels_impl.h"
}  // namespace
}  // namespace portable_kernels

const BlockKernels& portable_block_kernels() {
  return portable_kernels::kKernels;
}

}  // namespace stepguard
