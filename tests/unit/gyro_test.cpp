// The gyroscope's way to the ground tracker: the interval integrated per frame, the
// rotation from the IMU's axes to the camera's, and the rates of tilt and roll.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <opencv2/calib3d.hpp>

#include "config/imu_axes.h"
#include "pipeline/geometry/ground_geometry.h"
#include "pipeline/ground/gyro_integrator.h"

namespace stepguard::gyro_test {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

ImuSample sample_at(std::int64_t t_ns, const cv::Vec3d& gyro) {
  ImuSample s;
  s.t_ns = t_ns;
  s.gyro_rad_s = gyro;
  return s;
}

TEST(GyroIntegrator, FramesTileTheStreamAndIntegrateARampExactly) {
  // The IMU's x is the camera's z (forward), its y the camera's -x, its z the camera's -y.
  const cv::Matx33d camera_from_imu = parse_camera_axes("-y,-z,x", nullptr).value();
  GyroIntegrator gyro(camera_from_imu);
  // 200 Hz, a rate rising linearly about the IMU's y: w_y = 0.5 + 2 t rad/s. The
  // trapezoidal rule integrates a ramp exactly: 0.5 t + t^2.
  const auto rate = [](double t) { return 0.5 + 2.0 * t; };
  const auto integral = [](double t) { return 0.5 * t + t * t; };
  std::int64_t previous_end = -1;
  double total = 0.0;
  int next = 0;
  for (int frame = 1; frame <= 10; ++frame) {
    const std::int64_t frame_ns = frame * 33'333'333LL;
    for (; next * 5'000'000LL <= frame_ns; ++next) {
      const double t = next * 0.005;
      gyro.add(sample_at(next * 5'000'000LL, cv::Vec3d(0.0, rate(t), 0.0)));
    }
    const GyroInterval interval = gyro.take();
    ASSERT_GE(interval.samples, 2) << frame;
    if (previous_end >= 0) {
      EXPECT_EQ(interval.begin_ns, previous_end) << "frame " << frame << " left a hole";
    }
    EXPECT_LE(interval.end_ns, frame_ns);
    EXPECT_GT(interval.end_ns, frame_ns - 5'000'000LL);
    const double t0 = static_cast<double>(interval.begin_ns) * 1e-9;
    const double t1 = static_cast<double>(interval.end_ns) * 1e-9;
    // The IMU's +y is the camera's -x.
    EXPECT_NEAR(interval.rotation_rad[0], -(integral(t1) - integral(t0)), 1e-12) << frame;
    EXPECT_NEAR(interval.rotation_rad[1], 0.0, 1e-15);
    EXPECT_NEAR(interval.mean_rate_rad_s()[0], -(integral(t1) - integral(t0)) / (t1 - t0), 1e-9);
    // The running integral since the first sample (t = 0), for consumers that skip frames.
    EXPECT_EQ(interval.epoch, 1U);
    EXPECT_NEAR(interval.integral_rad[0], -integral(t1), 1e-12) << frame;
    total += interval.rotation_rad[0];
    previous_end = interval.end_ns;
  }
  EXPECT_NEAR(total, -integral(static_cast<double>(previous_end) * 1e-9), 1e-12);
}

TEST(GyroIntegrator, AStallIsNotBridgedAndNoSamplesGiveNoInterval) {
  GyroIntegrator gyro;
  EXPECT_EQ(gyro.take().samples, 0);
  for (int i = 0; i <= 4; ++i) {
    gyro.add(sample_at(i * 5'000'000LL, cv::Vec3d(1.0, 0.0, 0.0)));
  }
  gyro.add(sample_at(3'000'000LL, cv::Vec3d(50.0, 0.0, 0.0)));  // out of order: ignored
  EXPECT_NEAR(gyro.take().rotation_rad[0], 0.020, 1e-12);
  const GyroInterval nothing_new = gyro.take();
  EXPECT_EQ(nothing_new.span_s(), 0.0);
  EXPECT_EQ(nothing_new.mean_rate_rad_s(), cv::Vec3d());
  // 0.3 s without a sample, then two: only the time after the stall is integrated.
  gyro.add(sample_at(320'000'000LL, cv::Vec3d(2.0, 0.0, 0.0)));
  gyro.add(sample_at(325'000'000LL, cv::Vec3d(2.0, 0.0, 0.0)));
  const GyroInterval after = gyro.take();
  EXPECT_EQ(after.begin_ns, 320'000'000LL);
  EXPECT_NEAR(after.rotation_rad[0], 0.010, 1e-12);
  EXPECT_EQ(after.epoch, nothing_new.epoch + 1) << "a stall must start a new running integral";
  EXPECT_NEAR(after.integral_rad[0], 0.010, 1e-12);
}

TEST(CameraAxes, AreReadAsSignedImuAxesAndMirrorsAreRefused) {
  EXPECT_EQ(parse_camera_axes("x,y,z", nullptr).value(), cv::Matx33d::eye());
  const cv::Matx33d r = parse_camera_axes(" -y, -z , +x", nullptr).value();
  EXPECT_EQ(r * cv::Vec3d(1.0, 0.0, 0.0), cv::Vec3d(0.0, 0.0, 1.0));   // IMU x: forward
  EXPECT_EQ(r * cv::Vec3d(0.0, 1.0, 0.0), cv::Vec3d(-1.0, 0.0, 0.0));  // IMU y: left
  EXPECT_EQ(r * cv::Vec3d(0.0, 0.0, 1.0), cv::Vec3d(0.0, -1.0, 0.0));  // IMU z: up
  for (const char* bad : {"x,x,z", "x,y", "x,y,z,x", "a,b,c", "-x,y,z", "", "xy,z"}) {
    std::string error;
    EXPECT_FALSE(parse_camera_axes(bad, &error).has_value()) << bad;
    EXPECT_NE(error.find(std::string("'") + bad + "'"), std::string::npos) << error;
  }
  std::string error;
  parse_camera_axes("-x,y,z", &error);
  EXPECT_NE(error.find("mirror"), std::string::npos) << error;
}

// Tilt and roll of the down direction d seen from the camera (Mount's convention).
Mount mount_of_down(const cv::Vec3d& d) {
  Mount m;
  m.tilt_deg = std::asin(d[2]) / kDegree;
  m.roll_deg = std::atan2(d[0], d[1]) / kDegree;
  return m;
}

TEST(AttitudeRates, MatchTheMountOfACameraTurnedByTheRate) {
  // Turn the camera by w h: a world-fixed direction is then seen turned by -w h, i.e.
  // d(t + h) = R(-w h) d(t). Differentiate the mounts numerically.
  std::mt19937 random(3);
  std::uniform_real_distribution<double> angle(-30.0, 30.0), rate(-1.5, 1.5);
  constexpr double h = 1e-6;
  for (int trial = 0; trial < 200; ++trial) {
    Mount m;
    m.tilt_deg = 38.0 + angle(random);
    m.roll_deg = angle(random) / 2.0;
    const cv::Vec3d w(rate(random), rate(random), rate(random));
    cv::Matx33d turn;
    cv::Rodrigues(cv::Vec3d(-w * h), turn);
    const Mount after = mount_of_down(turn * floor_down(m));
    const AttitudeRates r = attitude_rates(m, w);
    EXPECT_NEAR(r.tilt_dps, (after.tilt_deg - m.tilt_deg) / h, 1e-3) << trial;
    EXPECT_NEAR(r.roll_dps, (after.roll_deg - m.roll_deg) / h, 1e-3) << trial;
  }
  // Pitching up about the camera's x lowers the tilt one for one; turning about the
  // optical axis is roll.
  Mount level;
  EXPECT_NEAR(attitude_rates(level, cv::Vec3d(kDegree, 0.0, 0.0)).tilt_dps, -1.0, 1e-9);
  EXPECT_NEAR(attitude_rates(level, cv::Vec3d(0.0, 0.0, kDegree)).roll_dps, 1.0, 1e-9);
}

}  // namespace
}  // namespace stepguard::gyro_test
