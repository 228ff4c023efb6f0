# tools/scenegen: renders synthetic stereo walks in the EuRoC layout, with labels.
add_library(stepguard_scenegen STATIC
  placeholder.cpp
)
target_link_libraries(stepguard_scenegen PUBLIC ${OpenCV_LIBS} yaml-cpp)
target_include_directories(stepguard_scenegen SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
