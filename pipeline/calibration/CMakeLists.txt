# pipeline/calibration/: calibrating the rig: chessboard corners, the stereo calibration,
# the mount from floor fits (the offline `stepguard calibrate`).
add_library(stepguard_calibration STATIC
  chessboard_corners.cpp
  mount_calibration.cpp
  stereo_calibrator.cpp
)
target_link_libraries(stepguard_calibration PUBLIC stepguard_stereo stepguard_ground
                                                   stepguard_geometry opencv_core
                                                   opencv_imgproc opencv_calib3d Eigen3::Eigen)
target_include_directories(stepguard_calibration SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
