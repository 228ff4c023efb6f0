#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "drivers/euroc_imu.h"
#include "pipeline/geometry/stereo_calibration.h"

namespace stepguard {

// Writes a stereo session in the EuRoC/ASL layout that ReplaySource reads:
// mav0/cam0|cam1/data.csv + data/<t_ns>.png, their sensor.yaml (pinhole, radial-
// tangential, T_BS with cam0 as the body frame), mav0/imu0/data.csv and its sensor.yaml
// when IMU samples come, and calibration.yaml (OpenCV's stereo model, every distortion term kept)
// at the top, which `stepguard replay --calibration` also reads. Rows are flushed as they are
// written, so a session cut short (power lost, SD card pulled) keeps every whole frame.
// Errors (cannot create, disk full) throw RecordingError naming the file.
class EurocWriter {
 public:
  EurocWriter(const std::string& dir, const StereoCalibration& calibration);
  ~EurocWriter();
  EurocWriter(const EurocWriter&) = delete;
  EurocWriter& operator=(const EurocWriter&) = delete;

  // Both 8-bit grey views of one instant, at the calibration's size.
  void write_pair(std::int64_t t_ns, const cv::Mat& left, const cv::Mat& right);
  // How the IMU sits on the rig (w_camera = R w_imu) and its rate (0: not known), for the
  // imu0/sensor.yaml written with the first sample; without it no sensor.yaml is written
  // (an extrinsic nobody knew is not made up).
  void set_imu(const cv::Matx33d& camera_from_imu, double rate_hz);
  void write_imu(const ImuSample& sample);
  // Flushes and closes every file; the destructor does it too, quietly.
  void close();

  std::uint64_t pairs_written() const { return pairs_; }

 private:
  void write_image(const std::string& camera_dir, std::int64_t t_ns, const cv::Mat& image);

  std::string dir_;
  cv::Size size_;
  std::FILE* cam0_csv_ = nullptr;
  std::FILE* cam1_csv_ = nullptr;
  std::FILE* imu_csv_ = nullptr;
  cv::Matx33d camera_from_imu_ = cv::Matx33d::eye();
  bool imu_known_ = false;
  double imu_rate_hz_ = 0.0;
  std::uint64_t pairs_ = 0;
  std::int64_t last_t_ns_ = -1;
};

// The sensor.yaml of one camera of a calibration (camera 0 left, 1 right), as EuRoC writes
// it; throws RecordingError when the model does not fit (more than 5 distortion terms).
std::string euroc_sensor_yaml(const StereoCalibration& calibration, int camera);

}  // namespace stepguard
