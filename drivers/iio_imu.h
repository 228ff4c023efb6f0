#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/euroc_imu.h"
#include "drivers/iio_scan.h"
#include "drivers/imu_params.h"

namespace stepguard {

// Where IIO lives: the real system, or a sysfs-shaped tree a test builds.
struct IioRoots {
  std::string sysfs = "/sys/bus/iio/devices";
  std::string dev = "/dev";
};

// An accelerometer and gyroscope read through Linux IIO, as ImuSamples in SI units.
//
// The device is found by its name file, its iio:deviceN, or its sysfs path. Each axis is
// (raw + offset) x scale, from in_accel_{x,y,z}_raw and in_anglvel_{x,y,z}_raw with the
// per-axis or shared _scale and _offset files (m/s^2 and rad/s per count, as the IIO ABI
// defines them). Where the device has a buffer, the six channels and in_timestamp are
// enabled in scan_elements, the clock is set to monotonic, and records are read from
// /dev/iio:deviceN and decoded by their scan types; otherwise the _raw files are read at
// rate_hz and stamped with CLOCK_MONOTONIC. What the device lacks (a channel, a scale) is
// a DeviceError naming the file; a device that stops (read fails, or returns nothing) is a
// DeviceError with lost() set.
class IioImu {
 public:
  explicit IioImu(const ImuParams& params, const IioRoots& roots = {});
  ~IioImu();
  IioImu(const IioImu&) = delete;
  IioImu& operator=(const IioImu&) = delete;

  // The next sample, waiting up to timeout_ms; false when none came in that time.
  bool read(ImuSample& sample, int timeout_ms);

  bool buffered() const { return fd_ >= 0; }
  const std::string& name() const { return name_; }
  const std::string& sysfs_dir() const { return dir_; }

 private:
  struct Axis {
    std::string raw_path;
    double scale = 1.0;
    double offset = 0.0;
    int raw_fd = -1;        // polled mode: the _raw file, kept open and re-read
    int scan_channel = -1;  // buffered mode: its place in channels_
  };

  void find_device(const std::string& wanted, const IioRoots& roots);
  Axis axis(const std::string& kind, char which) const;
  void start_buffer(const IioRoots& roots);
  bool read_buffered(ImuSample& sample, int timeout_ms);
  bool read_polled(ImuSample& sample, int timeout_ms);

  ImuParams params_;
  std::string dir_;
  std::string name_;
  std::string device_number_;  // "iio:deviceN"
  std::array<Axis, 3> accel_{};
  std::array<Axis, 3> gyro_{};
  std::vector<IioScanChannel> channels_;
  int timestamp_channel_ = -1;
  std::size_t record_bytes_ = 0;
  std::vector<std::uint8_t> pending_;  // bytes read, not yet a whole record
  std::size_t pending_bytes_ = 0;
  int fd_ = -1;
  std::int64_t next_poll_ns_ = 0;
};

}  // namespace stepguard
