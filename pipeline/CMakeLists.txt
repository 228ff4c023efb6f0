# pipeline/: frame and hazard types, the algorithms and the stage runtime. Knows nothing of
# devices, files, YAML or systemd.
add_library(stepguard_pipeline STATIC
  area_reducer.cpp
  block_matcher.cpp
  block_matcher_reference.cpp
  coarse_guard.cpp
  search_bands.cpp
  classification_metrics.cpp
  disparity_metrics.cpp
  dropoff_classifier.cpp
  ground_geometry.cpp
  ground_plane_fitter.cpp
  gait_model.cpp
  ground_tracker.cpp
  hazard_report.cpp
  latency_recorder.cpp
  stereo_matcher.cpp
  stereo_pairing.cpp
  stereo_pipeline.cpp
  stereo_stages.cpp
  threshold_training.cpp
  operating_curve.cpp
  stereo_rectifier.cpp
)
target_link_libraries(stepguard_pipeline PUBLIC ${OpenCV_LIBS} Eigen3::Eigen Threads::Threads)
target_include_directories(stepguard_pipeline SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} ${READERWRITERQUEUE_INCLUDE_DIR})
