#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace stepguard {

// One inertial sample in the IMU's own axes, as EuRoC's imu0/data.csv stores it and a
// Linux IIO device delivers it (CLOCK_MONOTONIC timestamps, like the cameras').
struct ImuSample {
  std::int64_t t_ns = 0;
  cv::Vec3d gyro_rad_s;  // w_RS_S: angular rate
  cv::Vec3d accel_m_s2;  // a_RS_S: specific force
};

}  // namespace stepguard
