#include "config/imu_axes.h"

namespace stepguard {

std::optional<cv::Matx33d> parse_camera_axes(std::string_view text, std::string* error) {
  const auto refuse = [&](const std::string& why) -> std::optional<cv::Matx33d> {
    if (error != nullptr) {
      *error = "'" + std::string(text) + "': " + why;
    }
    return std::nullopt;
  };
  cv::Matx33d r = cv::Matx33d::zeros();
  bool used[3] = {false, false, false};
  std::size_t at = 0;
  for (int row = 0; row < 3; ++row) {
    const std::size_t end = std::min(text.find(',', at), text.size());
    std::string_view item = text.substr(at, end - at);
    while (!item.empty() && item.front() == ' ') {
      item.remove_prefix(1);
    }
    while (!item.empty() && item.back() == ' ') {
      item.remove_suffix(1);
    }
    double sign = 1.0;
    if (!item.empty() && (item.front() == '-' || item.front() == '+')) {
      sign = item.front() == '-' ? -1.0 : 1.0;
      item.remove_prefix(1);
    }
    if (item.size() != 1 || item[0] < 'x' || item[0] > 'z') {
      return refuse("expected three signed IMU axes such as \"-y,-z,x\" (the camera's x, y, z)");
    }
    const int axis = item[0] - 'x';
    if (used[axis]) {
      return refuse(std::string("the IMU's ") + item[0] + " axis is named twice");
    }
    used[axis] = true;
    r(row, axis) = sign;
    if (row < 2 && end == text.size()) {
      return refuse("expected three signed IMU axes such as \"-y,-z,x\" (the camera's x, y, z)");
    }
    at = end + 1;
  }
  if (at <= text.size()) {
    return refuse("expected three signed IMU axes such as \"-y,-z,x\" (the camera's x, y, z)");
  }
  if (cv::determinant(r) < 0.0) {
    return refuse("a mirror image, not a turn of the axes (flip one sign)");
  }
  return r;
}

}  // namespace stepguard
