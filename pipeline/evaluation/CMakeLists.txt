# pipeline/evaluation/: measuring the pipeline against labels: the papers' metrics,
# threshold training, operating curves (the offline `stepguard eval` and `train`).
add_library(stepguard_evaluation STATIC
  classification_metrics.cpp
  disparity_metrics.cpp
  operating_curve.cpp
  threshold_training.cpp
)
target_link_libraries(stepguard_evaluation PUBLIC stepguard_hazards stepguard_ground
                                                  stepguard_geometry opencv_core opencv_imgproc
                                                  Eigen3::Eigen)
target_include_directories(stepguard_evaluation SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
