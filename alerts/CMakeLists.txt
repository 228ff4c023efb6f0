# alerts/: the arbiter (what to tell the user, when) and the cue vocabulary.
add_library(stepguard_alerts STATIC
  arbiter.cpp
  audio_cue_player.cpp
  haptic_pattern.cpp
  haptic_player.cpp
  tone.cpp
)
target_link_libraries(stepguard_alerts PUBLIC stepguard_pipeline)
