# libFuzzer programs, one per target of fuzz_targets.h, built by the fuzz preset (clang,
# every object instrumented, ASan and UBSan) and run by scripts/fuzz. The unit tests replay
# the seed corpus and the regression inputs through the same targets in every build.
add_library(stepguard_fuzz_targets STATIC fuzz_targets.cpp)
target_link_libraries(stepguard_fuzz_targets PUBLIC stepguard_config stepguard_drivers)
foreach(target image config csv calibration)
  add_executable(stepguard_fuzz_${target} fuzz_main.cpp)
  target_compile_definitions(stepguard_fuzz_${target} PRIVATE STEPGUARD_FUZZ_TARGET=${target})
  target_link_libraries(stepguard_fuzz_${target} PRIVATE stepguard_fuzz_targets)
  target_link_options(stepguard_fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
