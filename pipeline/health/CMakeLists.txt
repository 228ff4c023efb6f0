# pipeline/health/: the rig checking its own eyes: frozen cameras, the rows' alignment, the
# floor's disparity bias, and what the drop-off margins tolerate. Knows the geometry only.
add_library(stepguard_health STATIC
  calibration_monitor.cpp
  calibration_tolerance.cpp
  floor_bias.cpp
  frame_change.cpp
  frozen_camera_detector.cpp
  row_alignment.cpp
)
target_link_libraries(stepguard_health PUBLIC stepguard_geometry opencv_core Eigen3::Eigen)
target_include_directories(stepguard_health SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
