#pragma once

#include "pipeline/stereo/block_kernels.h"

// The kernel builds each instruction-set file exports, for block_kernels.cpp to choose
// from after checking the CPU. Not for other callers: use block_kernels.h.

namespace stepguard {

// The 128-bit SIMD build (SSE2, or NEON on 32-bit ARM), or nullptr where none was built.
// Unchecked: the CPU may lack NEON.
const BlockKernels* simd128_kernels_built();

// The AVX2 build, or nullptr where none was built (not x86-64). Unchecked.
const BlockKernels* avx2_kernels_built();

}  // namespace stepguard
