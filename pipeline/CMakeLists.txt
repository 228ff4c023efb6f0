# pipeline/: the algorithms and the stage runtime, a folder and a library per stage of the
# data flow (docs/design.md). Knows nothing of devices, files, YAML or systemd; the link
# graph below and tests/layout/check_layers.sh keep each stage to what it may know.
add_subdirectory(geometry)
add_subdirectory(stereo)
add_subdirectory(health)
add_subdirectory(ground)
add_subdirectory(hazards)
add_subdirectory(calibration)
add_subdirectory(evaluation)
add_subdirectory(runtime)

# Every stage, for the layers above the pipeline (alerts, drivers, config, daemon).
add_library(stepguard_pipeline INTERFACE)
target_link_libraries(stepguard_pipeline INTERFACE stepguard_runtime stepguard_calibration
                                                   stepguard_evaluation)
