#pragma once

#include <string>

#include "pipeline/stereo_calibration.h"

namespace stepguard {

// Reads the stereo calibration of an EuRoC/ASL recording from mav0/cam0/sensor.yaml and
// mav0/cam1/sensor.yaml (pinhole, radial-tangential; extrinsics from the T_BS of each
// camera). Throws RecordingError naming the file, line and key that is missing or wrong.
StereoCalibration read_euroc_calibration(const std::string& mav0_dir);

// Reads a calibration file in OpenCV's FileStorage YAML (image_width, image_height, K1, D1,
// K2, D2, R, T), the format `stepguard calibrate` writes. Throws RecordingError.
StereoCalibration read_calibration_file(const std::string& path);

// Writes the same format.
void write_calibration_file(const std::string& path, const StereoCalibration& calibration);

}  // namespace stepguard
