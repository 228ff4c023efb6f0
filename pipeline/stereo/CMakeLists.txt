# pipeline/stereo/: rectify, reduce and match: the disparity image, and the matcher kernels
# (scalar, SIMD, AVX2, NEON). Knows the geometry; nothing of the ground tracker or the
# hazards.
add_library(stepguard_stereo STATIC
  area_reducer.cpp
  block_kernels.cpp
  block_kernels_avx2.cpp
  block_kernels_portable.cpp
  block_kernels_simd.cpp
  block_matcher.cpp
  block_matcher_reference.cpp
  coarse_guard.cpp
  depth_to_disparity.cpp
  search_bands.cpp
  stereo_matcher.cpp
  stereo_rectifier.cpp
)
target_link_libraries(stepguard_stereo PUBLIC stepguard_geometry opencv_core opencv_imgproc
                                              opencv_calib3d Eigen3::Eigen)
target_include_directories(stepguard_stereo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# On 32-bit ARM the SIMD kernels are NEON, built for it and chosen at run time
# (block_kernels_simd.cpp checks AT_HWCAP); Debian's armhf baseline has no NEON. The
# dispatch mode gives OpenCV's intrinsics a namespace of their own in that file.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
  set_source_files_properties(block_kernels_simd.cpp PROPERTIES
    COMPILE_OPTIONS "-mfpu=neon" COMPILE_DEFINITIONS "CV_CPU_DISPATCH_MODE=NEON")
endif()

# On x86-64 a third build of the kernels uses AVX2, chosen at run time where the CPU has it
# (block_kernels_avx2.cpp); only that file is compiled for AVX2.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  set_source_files_properties(block_kernels_avx2.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx2" COMPILE_DEFINITIONS "CV_CPU_DISPATCH_MODE=AVX2;STEPGUARD_BUILD_AVX2")
endif()

# ThreadSanitizer: the matcher's kernels work on buffers one matcher owns, and what they
# hand to other threads (the disparity image) is written outside them, in instrumented
# code; the scalar reference is single-threaded test code. Left uninstrumented, they keep
# the TSan build's walks at a usable speed.
if(STEPGUARD_SANITIZE MATCHES "thread")
  set_property(SOURCE block_kernels_simd.cpp block_kernels_avx2.cpp block_kernels_portable.cpp
    block_matcher_reference.cpp APPEND PROPERTY COMPILE_OPTIONS "-fno-sanitize=thread")
endif()
