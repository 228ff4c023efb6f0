# drivers/: frame sources (recorded sequences now; cameras later). Knows nothing of hazards.
add_library(stepguard_drivers STATIC
  placeholder.cpp
)
target_link_libraries(stepguard_drivers PUBLIC stepguard_pipeline yaml-cpp)
