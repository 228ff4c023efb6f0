#include "daemon/configured_source.h"

#include <stdexcept>
#include <utility>

#include "config/config_error.h"
#include "daemon/service.h"
#include "drivers/calibration_io.h"
#include "pipeline/geometry/calibration_check.h"
#include "pipeline/stereo/depth_to_disparity.h"

namespace stepguard {

ConfiguredSource open_configured_source(const Config& config, Logger& logger,
                                        std::function<void(bool lost)> on_camera) {
  ConfiguredSource opened;
  auto on_event = [&logger, on_camera = std::move(on_camera)](const CameraEvent& event) {
    if (event.lost) {
      logger.error("camera lost: " + event.reason, {{"FAULT", "camera"}, {"DEVICE", event.device}});
    } else {
      logger.info("camera back", {{"DEVICE", event.device}});
    }
    if (on_camera) {
      on_camera(event.lost);
    }
  };
  if (config.source.type == SourceType::kOpenni2) {
    opened.depth_camera =
        std::make_unique<Openni2DepthSource>(config.depth, config.camera, std::move(on_event));
    opened.name = "openni2:" + opened.depth_camera->device_name();
    opened.source = opened.depth_camera.get();
    return opened;
  }
  if (config.source.type == SourceType::kV4l2 || config.source.type == SourceType::kLibcamera) {
    const CameraParams& camera = config.camera;
    opened.name = camera.layout == CameraLayout::kSideBySide
                      ? camera.left_device
                      : camera.left_device + "," + camera.right_device;
    if (config.source.type == SourceType::kV4l2) {
      opened.cameras = std::make_unique<V4l2StereoSource>(camera, std::move(on_event));
      opened.source = opened.cameras.get();
    } else {
      opened.name = "libcamera:" + opened.name;
      opened.libcamera = std::make_unique<LibcameraStereoSource>(camera, std::move(on_event));
      opened.source = opened.libcamera.get();
    }
    return opened;
  }
  if (config.source.path.empty()) {
    throw std::invalid_argument("source.path: no recording to replay (set it in the config)");
  }
  opened.name = config.source.path;
  auto warn = [&logger](std::string_view message) { logger.warning(message); };
  const ReplayOptions options{config.source.realtime, config.source.loop};
  if (config.source.type == SourceType::kTumRgbd) {
    opened.depth_replay = std::make_unique<TumRgbdSource>(config.source.path, config.depth,
                                                          config.recording, options, warn);
    opened.source = opened.depth_replay.get();
    return opened;
  }
  opened.replay =
      std::make_unique<ReplaySource>(config.source.path, config.recording, options, warn);
  opened.source = opened.replay.get();
  return opened;
}

void check_source_config(const Config& config, const std::string& file) {
  const SourceType type = config.source.type;
  if ((type == SourceType::kReplay || type == SourceType::kTumRgbd) && config.source.path.empty()) {
    throw ConfigError({{file, 0, 0, "source.path",
                        std::string("empty, and source.type ") +
                            (type == SourceType::kReplay ? "replay" : "tum-rgbd") +
                            " reads a recording folder: set source.path, or source.type v4l2, "
                            "libcamera or openni2 for live cameras (stepguard.yaml(5))"}});
  }
  if ((type == SourceType::kV4l2 || type == SourceType::kLibcamera) &&
      config.source.calibration_file.empty()) {
    throw ConfigError({{file, 0, 0, "source.calibration_file",
                        "empty, and live cameras need a stereo calibration (stepguard "
                        "calibrate writes one)"}});
  }
}

std::unique_ptr<ImuStream> open_configured_imu(const Config& config, const ConfiguredSource& frames,
                                               Logger& logger,
                                               std::function<void(bool lost)> on_imu) {
  if (!config.imu.enabled || !frames.live()) {
    return nullptr;
  }
  const std::string device = config.imu.device;
  return std::make_unique<ImuStream>(
      config.imu, [&logger, device, on_imu = std::move(on_imu)](bool lost, const std::string& why) {
        if (lost) {
          logger.error("IMU lost: " + why, {{"FAULT", "imu"}, {"DEVICE", device}});
        } else {
          logger.info("IMU back: " + why);
        }
        if (on_imu) {
          on_imu(lost);
        }
      });
}

StereoCalibration depth_camera_calibration(const DepthParams& depth) {
  StereoCalibration c;
  c.left.K = cv::Matx33d(depth.focal_px, 0.0, depth.cx_px, 0.0, depth.focal_px, depth.cy_px, 0.0,
                         0.0, 1.0);
  c.left.D.assign(5, 0.0);
  c.right = c.left;
  c.R = cv::Matx33d::eye();
  c.T = cv::Vec3d(-kDepthCameraBaselineM, 0.0, 0.0);
  c.image_size = cv::Size(depth.width_px, depth.height_px);
  return c;
}

StereoCalibration configured_calibration(const Config& config) {
  if (is_depth_source(config.source.type)) {
    StereoCalibration calibration = depth_camera_calibration(config.depth);
    if (const auto fault = check_stereo_calibration(calibration)) {
      throw std::invalid_argument(
          "depth.focal_px, depth.cx_px, depth.cy_px, depth.width_px, "
          "depth.height_px: " +
          fault->what);
    }
    return calibration;
  }
  if (config.source.type != SourceType::kReplay) {
    if (config.source.calibration_file.empty()) {
      throw std::invalid_argument(
          "source.calibration_file: live cameras need a stereo calibration (stepguard "
          "calibrate writes one)");
    }
    return read_calibration_file(config.source.calibration_file);
  }
  return calibration_for(config.source);
}

}  // namespace stepguard
