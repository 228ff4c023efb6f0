#pragma once

#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "pipeline/geometry/stereo_calibration.h"

namespace stepguard {

// Reads the stereo calibration of an EuRoC/ASL recording from mav0/cam0/sensor.yaml and
// mav0/cam1/sensor.yaml (pinhole, radial-tangential; extrinsics from the T_BS of each
// camera). Throws RecordingError naming the file, line and key that is missing or wrong.
StereoCalibration read_euroc_calibration(const std::string& mav0_dir);

// The rotation that turns the IMU's axes into the left camera's (w_camera = R w_imu), from
// the T_BS of mav0/imu0/sensor.yaml and of mav0/cam0/sensor.yaml (cam0 as the body frame
// when it has none); nothing when the recording has no imu0/sensor.yaml. Throws RecordingError for
// a file that is malformed or whose rotation is not one.
std::optional<cv::Matx33d> read_euroc_camera_from_imu(const std::string& mav0_dir);

// Reads a calibration file in OpenCV's FileStorage YAML (image_width, image_height, K1, D1,
// K2, D2, R, T), the format `stepguard calibrate` writes. Throws RecordingError.
StereoCalibration read_calibration_file(const std::string& path);

// Writes the same format.
void write_calibration_file(const std::string& path, const StereoCalibration& calibration);

}  // namespace stepguard
