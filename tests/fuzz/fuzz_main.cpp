// One libFuzzer program per target: STEPGUARD_FUZZ_TARGET names it (tests/fuzz/CMakeLists.txt).

#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stepguard::fuzz::STEPGUARD_FUZZ_TARGET(data, size);
  return 0;
}
