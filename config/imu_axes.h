#pragma once

#include <optional>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

namespace stepguard {

// How an IMU sits on the rig, as imu.camera_axes writes it: the left camera's x (right),
// y (down) and z (forward) axes, each as a signed axis of the IMU, e.g. "-y,-z,x" for an
// IMU whose x looks forward, y left and z up. An IMU soldered to a camera board is
// aligned with it up to such a turn; PX4's SENS_BOARD_ROT names the same set. Returns the
// rotation w_camera = R w_imu, or nothing (and why in *error) for a text that is not a
// right-handed turn of the axes.
std::optional<cv::Matx33d> parse_camera_axes(std::string_view text, std::string* error);

}  // namespace stepguard
