#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/ground/imu_sample.h"

namespace stepguard {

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
