#include "drivers/euroc_imu.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace stepguard::euroc_imu_test {
namespace {

namespace fs = std::filesystem;

TEST(EurocImu, ReadsSamplesAndNamesBadRows) {
  const fs::path dir = fs::temp_directory_path() / ("stepguard-imu-" + std::to_string(::getpid()));
  fs::create_directories(dir / "imu0");
  std::ofstream(dir / "imu0" / "data.csv")
      << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
         "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n"
      << "1000,0.1,0.2,0.3,9.8,0.0,-0.1\r\n"
      << "2000,0.1,0.2\n"
      << "500,0,0,0,0,0,0\n"
      << "3000,x,0,0,0,0,0\n"
      << "4000,-0.5,0,0,0,9.81,0\n";
  const EurocImu imu = read_euroc_imu(dir.string());
  fs::remove_all(dir);
  ASSERT_TRUE(imu.present);
  ASSERT_EQ(imu.samples.size(), 2U);
  EXPECT_EQ(imu.samples[0].t_ns, 1000);
  EXPECT_DOUBLE_EQ(imu.samples[0].gyro_rad_s[2], 0.3);
  EXPECT_DOUBLE_EQ(imu.samples[0].accel_m_s2[0], 9.8);
  EXPECT_DOUBLE_EQ(imu.samples[1].gyro_rad_s[0], -0.5);
  ASSERT_EQ(imu.problems.size(), 3U);
  EXPECT_NE(imu.problems[0].find("data.csv:3: expected 7 columns"), std::string::npos);
  EXPECT_NE(imu.problems[1].find("data.csv:4: timestamp 500 does not increase"), std::string::npos);
  EXPECT_NE(imu.problems[2].find("data.csv:5: not a row of numbers"), std::string::npos);
}

TEST(EurocImu, AbsentImuIsNotAnError) {
  const EurocImu imu = read_euroc_imu("/nonexistent/mav0");
  EXPECT_FALSE(imu.present);
  EXPECT_TRUE(imu.samples.empty());
}

}  // namespace
}  // namespace stepguard::euroc_imu_test
