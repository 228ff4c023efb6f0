# pipeline/: frame and hazard types, the algorithms and the stage runtime. Knows nothing of
# devices, files, YAML or systemd.
add_library(stepguard_pipeline STATIC
  area_reducer.cpp
  chessboard_corners.cpp
  block_matcher.cpp
  block_matcher_reference.cpp
  block_kernels.cpp
  block_kernels_avx2.cpp
  block_kernels_portable.cpp
  block_kernels_simd.cpp
  coarse_guard.cpp
  search_bands.cpp
  classification_metrics.cpp
  disparity_metrics.cpp
  dropoff_classifier.cpp
  ground_geometry.cpp
  stair_edge_cue.cpp
  plane_normal.cpp
  staircase_detector.cpp
  staircase_edges.cpp
  accessible_section.cpp
  obstacle_detector.cpp
  height_tally.cpp
  ground_plane_fitter.cpp
  gait_model.cpp
  ground_tracker.cpp
  gyro_integrator.cpp
  hazard_report.cpp
  mount_calibration.cpp
  latency_recorder.cpp
  stereo_matcher.cpp
  stereo_pairing.cpp
  stereo_pipeline.cpp
  stereo_stages.cpp
  depth_to_disparity.cpp
  threshold_training.cpp
  operating_curve.cpp
  stereo_rectifier.cpp
  stereo_calibrator.cpp
)
target_link_libraries(stepguard_pipeline PUBLIC opencv_core opencv_imgproc opencv_calib3d Eigen3::Eigen
                                                Threads::Threads)
target_include_directories(stepguard_pipeline SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} ${READERWRITERQUEUE_INCLUDE_DIR})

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
# code; the scalar reference is single-threaded test code. Instrumenting their every load
# made the walk and CLI tests 5x slower under TSan (the CLI test timed out).
if(STEPGUARD_SANITIZE MATCHES "thread")
  set_property(SOURCE block_kernels_simd.cpp block_kernels_avx2.cpp block_kernels_portable.cpp
    block_matcher_reference.cpp APPEND PROPERTY COMPILE_OPTIONS "-fno-sanitize=thread")
endif()
