#pragma once

#include <functional>
#include <memory>
#include <string>

#include "config/config.h"
#include "daemon/logger.h"
#include "drivers/imu_stream.h"
#include "drivers/libcamera_stereo_source.h"
#include "drivers/openni2_depth_source.h"
#include "drivers/replay_source.h"
#include "drivers/tum_rgbd_source.h"
#include "drivers/v4l2_stereo_source.h"
#include "pipeline/geometry/stereo_calibration.h"

namespace stepguard {

// The frame source a config names (source.type): a recording, live cameras through V4L2
// or libcamera, or a depth camera (a sequence, or OpenNI2), owned here, with a name for the
// log. Exactly one of the sources is set; source is it.
struct ConfiguredSource {
  std::unique_ptr<ReplaySource> replay;
  std::unique_ptr<TumRgbdSource> depth_replay;
  std::unique_ptr<V4l2StereoSource> cameras;
  std::unique_ptr<LibcameraStereoSource> libcamera;
  std::unique_ptr<Openni2DepthSource> depth_camera;
  FrameSource* source = nullptr;
  std::string name;  // the recording folder, or the camera devices

  bool live() const { return cameras != nullptr || libcamera != nullptr || depth_camera; }
  // Live cameras streaming now (false while lost, as when missing at startup).
  bool streaming() const {
    return cameras        ? cameras->streaming()
           : libcamera    ? libcamera->streaming()
           : depth_camera ? depth_camera->streaming()
                          : true;
  }
  // A recording's counters; nullptr for live capture.
  const ReplayStats* replay_stats() const {
    return replay ? &replay->stats() : depth_replay ? &depth_replay->stats() : nullptr;
  }
  // Live capture's counters; nullptr for a recording.
  const CaptureStats* capture_stats() const {
    return cameras        ? &cameras->stats()
           : libcamera    ? &libcamera->stats()
           : depth_camera ? &depth_camera->stats()
                          : nullptr;
  }
};

// What the configured source needs beyond each key's own range, which the service must
// refuse before it starts (a configuration error, not a device fault): a recording's
// source.path, live cameras' source.calibration_file. Throws ConfigError naming `file` and
// the key; the shipped file (a replay of no recording) is refused this way.
void check_source_config(const Config& config, const std::string& file);

// Opens the configured source. Camera losses and returns are logged (`camera lost`,
// FAULT=camera DEVICE=; `camera back`) and handed to on_camera(lost), from the capture
// thread. Configuration errors (no recording, a format the camera refuses) throw.
ConfiguredSource open_configured_source(const Config& config, Logger& logger,
                                        std::function<void(bool lost)> on_camera = {});

// The rig's IMU when imu.enabled is set and the source is live (a recording brings its
// own), else nullptr. Its losses and returns are logged (`IMU lost`, FAULT=imu; `IMU back`)
// and handed to on_imu(lost), from the IMU's thread. A device that refuses the
// configuration throws.
std::unique_ptr<ImuStream> open_configured_imu(const Config& config, const ConfiguredSource& frames,
                                               Logger& logger,
                                               std::function<void(bool lost)> on_imu = {});

// The calibration the configured source needs: source.calibration_file, else (recordings
// only) the recording's sensor.yaml. Live cameras without a calibration file are an error.
// A depth camera is the rectified pair of depth_camera_calibration().
StereoCalibration configured_calibration(const Config& config);

// A depth camera as the pipeline sees it: the depth section's pinhole camera, undistorted,
// paired with a twin kDepthCameraBaselineM to its right (pipeline/stereo/depth_to_disparity.h).
StereoCalibration depth_camera_calibration(const DepthParams& depth);

}  // namespace stepguard
