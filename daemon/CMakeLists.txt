# daemon/: main(), the command line, wiring of stages from config, logging.
add_library(stepguard_daemon STATIC
  alert_stage.cpp
  bench.cpp
  calibrate.cpp
  configured_source.cpp
  record.cpp
  eval.cpp
  eval_report.cpp
  eval_scene.cpp
  resolution_study.cpp
  svg_plot.cpp
  worst_frames.cpp
  labelled_replay.cpp
  output_bench.cpp
  stage_bench.cpp
  train.cpp
  logger.cpp
  service.cpp
  service_notifier.cpp
)
target_link_libraries(stepguard_daemon PUBLIC stepguard_config stepguard_drivers stepguard_alerts
                                              stepguard_pipeline CLI11::CLI11 PkgConfig::SYSTEMD)
add_executable(stepguard main.cpp)
target_link_libraries(stepguard PRIVATE stepguard_daemon)
