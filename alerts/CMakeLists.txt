# alerts/: what the user is told and how: the arbiter (what, when), the cue vocabulary,
# tone synthesis and motor patterns (pure), and the audio and haptic player threads, which
# reach devices only through the PcmOutput and MotorLines interfaces drivers/ implements.
add_library(stepguard_alerts STATIC
  arbiter.cpp
  audio_cue_player.cpp
  device_notices.cpp
  haptic_pattern.cpp
  haptic_player.cpp
  tone.cpp
)
target_link_libraries(stepguard_alerts PUBLIC stepguard_pipeline)
