# daemon/: the service. main() and the command line, the wiring of the stages from config,
# the alert stage, logging to journald and systemd's notifications.
add_library(stepguard_daemon STATIC
  alert_stage.cpp
  configured_source.cpp
  logger.cpp
  row_correction_keeper.cpp
  service.cpp
  service_notifier.cpp
)
target_link_libraries(stepguard_daemon PUBLIC stepguard_config stepguard_drivers stepguard_alerts
                                              stepguard_pipeline PkgConfig::SYSTEMD)

add_subdirectory(tools)

add_executable(stepguard main.cpp cli_checks.cpp)
target_link_libraries(stepguard PRIVATE stepguard_tools stepguard_daemon CLI11::CLI11)
