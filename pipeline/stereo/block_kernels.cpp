// Which kernel builds this CPU runs. Built for the baseline instruction set: it runs
// before any check, so it must not be compiled with -mfpu=neon or -mavx2 as the builds'
// own files are.
#include "pipeline/stereo/block_kernels.h"

#include "pipeline/stereo/block_kernels_builds.h"

#if defined(__arm__)
#include <asm/hwcap.h>
#include <sys/auxv.h>
#endif

namespace stepguard {

const BlockKernels* simd_block_kernels() {
#if defined(__arm__)
  if ((getauxval(AT_HWCAP) & HWCAP_NEON) == 0) {
    return nullptr;  // Debian's armhf baseline does not promise NEON
  }
#endif
  return simd128_kernels_built();
}

const BlockKernels* avx2_block_kernels() {
#if defined(__x86_64__)
  // libgcc's check includes the OS saving the 256-bit registers (XCR0).
  if (!__builtin_cpu_supports("avx2")) {
    return nullptr;
  }
#endif
  return avx2_kernels_built();
}

const BlockKernels& best_block_kernels() {
  const BlockKernels* avx2 = avx2_block_kernels();
  const BlockKernels* simd = simd_block_kernels();
  return avx2 ? *avx2 : (simd ? *simd : portable_block_kernels());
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
