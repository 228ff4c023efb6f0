# pipeline/runtime/: the stage runtime: frames, queues, pairing, latency, the stages
# composed and the pipeline's threads. Composes every stage above.
add_library(stepguard_runtime STATIC
  latency_recorder.cpp
  stereo_pairing.cpp
  stereo_pipeline.cpp
  stereo_stages.cpp
)
target_link_libraries(stepguard_runtime PUBLIC stepguard_stereo stepguard_health stepguard_ground
                                               stepguard_hazards stepguard_geometry
                                               Threads::Threads opencv_core opencv_imgproc
                                               Eigen3::Eigen)
target_include_directories(stepguard_runtime SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_include_directories(stepguard_runtime SYSTEM PUBLIC ${READERWRITERQUEUE_INCLUDE_DIR})
