#include "drivers/euroc_imu.h"

#include <filesystem>

#include "drivers/csv_rows.h"

namespace stepguard {

EurocImu read_euroc_imu(const std::string& mav0_dir) {
  EurocImu imu;
  imu.csv_path = mav0_dir + "/imu0/data.csv";
  if (!std::filesystem::exists(imu.csv_path)) {
    return imu;
  }
  imu.present = true;
  for_each_csv_row(
      imu.csv_path, "the IMU data", [&](int row, const std::vector<std::string_view>& fields) {
        const std::string where = imu.csv_path + ":" + std::to_string(row) + ": ";
        if (fields.size() != 7) {
          imu.problems.push_back(where +
                                 "expected 7 columns (t_ns, 3 gyro, 3 accelerometer), got " +
                                 std::to_string(fields.size()));
          return;
        }
        ImuSample sample;
        double v[6] = {};
        bool numbers = parse_field(fields[0], sample.t_ns);
        for (std::size_t i = 0; numbers && i < 6; ++i) {
          numbers = parse_field(fields[i + 1], v[i]);
        }
        if (!numbers) {
          imu.problems.push_back(where + "not a row of numbers");
          return;
        }
        if (!imu.samples.empty() && sample.t_ns <= imu.samples.back().t_ns) {
          imu.problems.push_back(where + "timestamp " + std::string(fields[0]) +
                                 " does not increase");
          return;
        }
        sample.gyro_rad_s = cv::Vec3d(v[0], v[1], v[2]);
        sample.accel_m_s2 = cv::Vec3d(v[3], v[4], v[5]);
        imu.samples.push_back(sample);
      });
  return imu;
}

}  // namespace stepguard
