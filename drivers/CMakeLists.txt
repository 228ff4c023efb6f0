# drivers/: devices: frame sources (recorded sequences, V4L2 cameras), ALSA playback,
# espeak-ng phrases, GPIO motor lines. Knows no hazard logic.
add_library(stepguard_drivers STATIC
  alsa_playback.cpp
  calibration_io.cpp
  csv_rows.cpp
  euroc_imu.cpp
  labels_csv.cpp
  libcamera_stereo_source.cpp
  euroc_index.cpp
  euroc_writer.cpp
  file_io.cpp
  row_correction_file.cpp
  gpiod_motor_lines.cpp
  grey_converter.cpp
  iio_imu.cpp
  iio_scan.cpp
  imu_frame_source.cpp
  image_files.cpp
  imu_stream.cpp
  jpeg_decoder.cpp
  jpeg_file.cpp
  replay_source.cpp
  replay_clock.cpp
  camera_health.cpp
  tum_index.cpp
  tum_rgbd_source.cpp
  openni2_depth_source.cpp
  speech_synth.cpp
  v4l2_camera.cpp
  v4l2_stereo_source.cpp
)
target_link_libraries(stepguard_drivers PUBLIC stepguard_alerts stepguard_pipeline yaml-cpp PkgConfig::ALSA
                                               PkgConfig::ESPEAK_NG PkgConfig::GPIOD PkgConfig::LIBPNG
                                               PkgConfig::LIBJPEG PkgConfig::LIBCAMERA)

# OpenNI2 depth cameras where libopenni2-dev is installed (scripts/deps installs it; the
# armhf sysroot does not, and that build says so when source.type is openni2). Not in the
# ThreadSanitizer build: libOpenNI2's own static initialisers unlock a mutex they never
# locked, which TSan reports in every process that loads it (before main); its tests run
# in the device VM on the release build.
if(OPENNI2_FOUND AND NOT STEPGUARD_SANITIZE MATCHES "thread")
  target_link_libraries(stepguard_drivers PUBLIC PkgConfig::OPENNI2)
  target_compile_definitions(stepguard_drivers PUBLIC STEPGUARD_HAVE_OPENNI2=1)
endif()
