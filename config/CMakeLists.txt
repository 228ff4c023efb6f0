# config/: the parameter declarations, YAML loading and validation, the shipped YAML.
add_library(stepguard_config STATIC
  config_error.cpp
  config_loader.cpp
  config_render.cpp
  imu_axes.cpp
  parameter_values.cpp
  parameters.cpp
)
target_link_libraries(stepguard_config PUBLIC stepguard_pipeline yaml-cpp)
