#pragma once

#include <cstdint>

namespace stepguard::testing {

// Counts heap allocations (malloc, calloc, realloc, posix_memalign, aligned_alloc,
// memalign, and so operator new) made by any thread while counting is on. The test binary
// replaces glibc's allocator entry points, forwarding to glibc's own (__libc_malloc ...).
void start_counting_allocations();
std::uint64_t stop_counting_allocations();

}  // namespace stepguard::testing
