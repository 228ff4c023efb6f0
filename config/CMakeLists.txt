# config/: the parameter declarations, YAML loading and validation, the shipped YAML.
add_library(stepguard_config STATIC
  placeholder.cpp
)
target_link_libraries(stepguard_config PUBLIC stepguard_pipeline yaml-cpp)
