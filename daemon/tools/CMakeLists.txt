# daemon/tools/: the offline verbs (eval, train, calibrate, record, bench) and what they
# write (the report, its plots, the worst frames). They use the service; it never uses them.
add_library(stepguard_tools STATIC
  bench.cpp
  calibrate.cpp
  calibration_check.cpp
  eval.cpp
  eval_report.cpp
  eval_scene.cpp
  labelled_replay.cpp
  output_bench.cpp
  record.cpp
  resolution_study.cpp
  robustness_matrix.cpp
  stage_bench.cpp
  svg_plot.cpp
  train.cpp
  worst_frames.cpp
)
target_link_libraries(stepguard_tools PUBLIC stepguard_daemon)
