# pipeline/: frame and hazard types, the algorithms and the stage runtime. Knows nothing of
# devices, files, YAML or systemd.
add_library(stepguard_pipeline STATIC
  hazard_report.cpp
)
target_link_libraries(stepguard_pipeline PUBLIC ${OpenCV_LIBS} Eigen3::Eigen Threads::Threads)
target_include_directories(stepguard_pipeline SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} ${READERWRITERQUEUE_INCLUDE_DIR})
