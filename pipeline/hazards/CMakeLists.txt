# pipeline/hazards/: what the floor and the disparity say: drop-offs, obstacles, the free
# path, the staircase model, the stair-edge cue, and the hazard report that carries them.
add_library(stepguard_hazards STATIC
  accessible_section.cpp
  dropoff_classifier.cpp
  hazard_report.cpp
  height_tally.cpp
  obstacle_detector.cpp
  stair_edge_cue.cpp
  staircase_detector.cpp
  staircase_edges.cpp
)
target_link_libraries(stepguard_hazards PUBLIC stepguard_health stepguard_ground stepguard_geometry opencv_core
                                               opencv_imgproc Eigen3::Eigen)
target_include_directories(stepguard_hazards SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
