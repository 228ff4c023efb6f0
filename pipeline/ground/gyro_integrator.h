#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "pipeline/ground/gyro_interval.h"
#include "pipeline/ground/imu_sample.h"

namespace stepguard {

// Integrates gyroscope samples into the GyroInterval of each frame: the rates turned into
// the camera's axes by the IMU's mounting rotation, then the trapezoidal rule between
// consecutive samples. Each interval starts at the sample the previous one ended on, so
// nothing between frames is lost or counted twice. A gap longer than max_gap_ns between
// samples (an IMU that stalled) is not bridged: the interval, and the running integral
// with a new epoch, restart after it. Pure and
// allocation-free; the sources that attach IMU data to frames own one each.
class GyroIntegrator {
 public:
  static constexpr std::int64_t kDefaultMaxGapNs = 100'000'000;  // 0.1 s: 20 samples at 200 Hz

  // camera_from_imu: the camera's axes as rows in the IMU's frame (w_camera = R w_imu).
  explicit GyroIntegrator(const cv::Matx33d& camera_from_imu = cv::Matx33d::eye(),
                          std::int64_t max_gap_ns = kDefaultMaxGapNs);

  // Adds a sample; samples come in rising time (one that does not is ignored).
  void add(const ImuSample& sample);

  // The interval since the last take(), ending at the newest sample added; the next one
  // starts there.
  GyroInterval take();

  // Forgets every sample (a replay that loops back to its start).
  void reset();

  const cv::Matx33d& camera_from_imu() const { return camera_from_imu_; }

 private:
  cv::Matx33d camera_from_imu_;
  std::int64_t max_gap_ns_;
  bool have_last_ = false;
  std::int64_t last_t_ns_ = 0;
  std::uint64_t epoch_ = 0;  // counts the restarts
  cv::Vec3d integral_rad_;   // since the epoch began
  cv::Vec3d last_rate_;      // camera axes
  GyroInterval open_;
};

}  // namespace stepguard
