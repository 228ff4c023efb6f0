# pipeline/geometry/: the rig and the floor in numbers: the mount, the rectified geometry,
# the plane that maps a floor to disparity, plane normals. Depends on nothing else of the
# pipeline.
add_library(stepguard_geometry STATIC
  calibration_check.cpp
  ground_geometry.cpp
  plane_normal.cpp
)
target_link_libraries(stepguard_geometry PUBLIC opencv_core opencv_imgproc Eigen3::Eigen)
target_include_directories(stepguard_geometry SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
