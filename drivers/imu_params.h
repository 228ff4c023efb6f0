#pragma once

#include <string>

namespace stepguard {

// The IMU on the rig, read through Linux IIO.
struct ImuParams {
  bool enabled = false;
  std::string device;      // the IIO device: its name ("mpu6050"), "iio:deviceN", or a path
  double rate_hz = 200.0;  // sampling_frequency asked of the driver; the polled read rate
  std::string trigger;     // trigger/current_trigger for buffered capture; empty = keep
  double timeout_s = 0.5;  // no sample for this long: the IMU is lost, a fault
  std::string camera_axes = "x,y,z";  // the camera's axes as signed IMU axes (config/imu_axes.h)
};

}  // namespace stepguard
