# pipeline/ground/: the floor: its fit, its tracker (gyroscope and gait), the IMU samples.
# Knows the geometry; nothing of the matcher or the hazards.
add_library(stepguard_ground STATIC
  gait_model.cpp
  ground_plane_fitter.cpp
  ground_tracker.cpp
  gyro_integrator.cpp
)
target_link_libraries(stepguard_ground PUBLIC stepguard_geometry opencv_core opencv_imgproc
                                              Eigen3::Eigen)
target_include_directories(stepguard_ground SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
