#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace stepguard {

// One inertial sample in the sensor frame, as EuRoC's imu0/data.csv stores it.
struct ImuSample {
  std::int64_t t_ns = 0;
  cv::Vec3d gyro_rad_s;  // w_RS_S: angular rate
  cv::Vec3d accel_m_s2;  // a_RS_S: specific force
};

// The IMU stream of a recording, or none when the recording has no imu0/.
struct EurocImu {
  bool present = false;
  std::string csv_path;
  std::vector<ImuSample> samples;
  std::vector<std::string> problems;  // "FILE:ROW: what is wrong", one per rejected row
};

// Reads mav0/imu0/data.csv (t_ns, then 3 gyro and 3 accelerometer columns) when it exists.
// Rows that are malformed or whose timestamp does not increase are rejected and named.
EurocImu read_euroc_imu(const std::string& mav0_dir);

}  // namespace stepguard
