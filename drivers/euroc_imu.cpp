#include "drivers/euroc_imu.h"

#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "drivers/recording_error.h"

namespace stepguard {

EurocImu read_euroc_imu(const std::string& mav0_dir) {
  EurocImu imu;
  imu.csv_path = mav0_dir + "/imu0/data.csv";
  if (!std::filesystem::exists(imu.csv_path)) {
    return imu;
  }
  std::ifstream in(imu.csv_path);
  if (!in) {
    throw RecordingError(imu.csv_path + ": cannot open the IMU data");
  }
  imu.present = true;
  std::string line;
  int row = 0;
  while (std::getline(in, line)) {
    ++row;
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
    }
    if (line.empty() || line.front() == '#') {
      continue;
    }
    const std::string where = imu.csv_path + ":" + std::to_string(row) + ": ";
    std::stringstream fields(line);
    std::string field;
    std::vector<std::string> columns;
    while (std::getline(fields, field, ',')) {
      columns.push_back(field);
    }
    if (columns.size() != 7) {
      imu.problems.push_back(where + "expected 7 columns (t_ns, 3 gyro, 3 accelerometer), got " +
                             std::to_string(columns.size()));
      continue;
    }
    ImuSample sample;
    const std::string& stamp = columns[0];
    const auto [end, ec] = std::from_chars(stamp.data(), stamp.data() + stamp.size(), sample.t_ns);
    double values[6] = {};
    bool numbers = ec == std::errc() && end == stamp.data() + stamp.size();
    for (std::size_t i = 0; numbers && i < 6; ++i) {
      try {
        std::size_t used = 0;
        values[i] = std::stod(columns[i + 1], &used);
        numbers = used > 0;
      } catch (const std::exception&) {
        numbers = false;
      }
    }
    if (!numbers) {
      imu.problems.push_back(where + "not a row of numbers");
      continue;
    }
    if (!imu.samples.empty() && sample.t_ns <= imu.samples.back().t_ns) {
      imu.problems.push_back(where + "timestamp " + stamp + " does not increase");
      continue;
    }
    sample.gyro_rad_s = cv::Vec3d(values[0], values[1], values[2]);
    sample.accel_m_s2 = cv::Vec3d(values[3], values[4], values[5]);
    imu.samples.push_back(sample);
  }
  return imu;
}

}  // namespace stepguard
