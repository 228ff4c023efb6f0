# drivers/: frame sources (recorded sequences now; cameras later). Knows nothing of hazards.
add_library(stepguard_drivers STATIC
  alsa_playback.cpp
  calibration_io.cpp
  csv_rows.cpp
  euroc_imu.cpp
  labels_csv.cpp
  euroc_index.cpp
  replay_source.cpp
  speech_synth.cpp
)
target_link_libraries(stepguard_drivers PUBLIC stepguard_alerts stepguard_pipeline yaml-cpp PkgConfig::ALSA
                                               PkgConfig::ESPEAK_NG)
