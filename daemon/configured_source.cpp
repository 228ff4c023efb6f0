#include "daemon/configured_source.h"

#include <stdexcept>
#include <utility>

#include "daemon/service.h"
#include "drivers/calibration_io.h"

namespace stepguard {

ConfiguredSource open_configured_source(const Config& config, Logger& logger,
                                        std::function<void(bool lost)> on_camera) {
  ConfiguredSource opened;
  if (config.source.type == SourceType::kV4l2 || config.source.type == SourceType::kLibcamera) {
    const CameraParams& camera = config.camera;
    opened.name = camera.layout == CameraLayout::kSideBySide
                      ? camera.left_device
                      : camera.left_device + "," + camera.right_device;
    auto on_event = [&logger, on_camera = std::move(on_camera)](const CameraEvent& event) {
      if (event.lost) {
        logger.error("camera lost: " + event.reason,
                     {{"FAULT", "camera"}, {"DEVICE", event.device}});
      } else {
        logger.info("camera back", {{"DEVICE", event.device}});
      }
      if (on_camera) {
        on_camera(event.lost);
      }
    };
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
  opened.replay = std::make_unique<ReplaySource>(
      config.source.path, config.recording,
      ReplayOptions{config.source.realtime, config.source.loop},
      [&logger](std::string_view message) { logger.warning(message); });
  opened.source = opened.replay.get();
  return opened;
}

StereoCalibration configured_calibration(const Config& config) {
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
