# tools/scenegen: renders synthetic stereo walks in the EuRoC layout, with labels.
add_library(stepguard_scenegen STATIC
  imu.cpp
  impairment_matrix.cpp
  impairments_yaml.cpp
  impairments.cpp
  labels.cpp
  motion.cpp
  photo_texture.cpp
  presets.cpp
  render.cpp
  scene.cpp
  scene_yaml.cpp
  sequence.cpp
  terrain.cpp
  texture.cpp
  truth_masks.cpp
)
target_link_libraries(stepguard_scenegen PUBLIC ${OpenCV_LIBS} yaml-cpp)
target_include_directories(stepguard_scenegen SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

add_executable(stepguard-scenegen main.cpp)
target_link_libraries(stepguard-scenegen PRIVATE stepguard_scenegen CLI11::CLI11)
