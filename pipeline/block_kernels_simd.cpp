// The block matcher's kernels in the machine's 128-bit SIMD: SSE2 on x86-64 (always
// there), NEON on 32-bit ARM, where this file is compiled with -mfpu=neon (see
// pipeline/CMakeLists.txt) and used only when the kernel reports NEON in AT_HWCAP.
#include <cstdint>

#include <opencv2/core/hal/intrin.hpp>

#include "pipeline/block_kernels.h"

#if defined(__arm__)
#include <asm/hwcap.h>
#include <sys/auxv.h>
#endif

namespace stepguard {

#if CV_SIMD128
namespace simd_kernels {
namespace {
#if CV_NEON
constexpr const char* kKernelsName = "NEON";
#else
constexpr const char* kKernelsName = "SSE2";
#endif
#include "pipeline/block_kernels_impl.h"
}  // namespace
}  // namespace simd_kernels
#endif

const BlockKernels* simd_block_kernels() {
#if CV_SIMD128
#if defined(__arm__)
  if ((getauxval(AT_HWCAP) & HWCAP_NEON) == 0) {
    return nullptr;
  }
#endif
  return &simd_kernels::kKernels;
#else
  return nullptr;
#endif
}

const BlockKernels& best_block_kernels() {
  return *runnable_block_kernels().back();
}

std::vector<const BlockKernels*> runnable_block_kernels() {
  std::vector<const BlockKernels*> kernels{&portable_block_kernels()};
  for (const BlockKernels* simd : {simd_block_kernels(), avx2_block_kernels()}) {
    if (simd != nullptr) {
      kernels.push_back(simd);
    }
  }
  return kernels;
}

}  // namespace stepguard
