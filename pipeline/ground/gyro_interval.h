#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace stepguard {

// What the gyroscope measured between one frame and the next: the angular rate turned
// into the left camera's axes (x right, y down, z along the optical axis) and integrated
// from the interval's first sample to its last. A frame without IMU data has none
// (samples < 2, span 0), and the ground tracker then predicts from its motion model.
// The interval is also carried as a running integral since the stream (re)started
// (epoch, integral_rad), so that a consumer that never saw some frames (a realtime
// pipeline drops frames when it falls behind) still gets the rotation since the last frame
// it did see, by difference.
struct GyroInterval {
  std::int64_t begin_ns = 0;  // the first sample's time (the previous interval's last)
  std::int64_t end_ns = 0;    // the last sample's time, at or before the frame's
  int samples = 0;            // samples spanned, both ends included
  cv::Vec3d rotation_rad;     // integral of the rate over [begin_ns, end_ns]
  std::uint64_t epoch = 0;    // which unbroken run of samples; 0: none yet
  cv::Vec3d integral_rad;     // integral of the rate from the epoch's first sample to end_ns

  double span_s() const { return static_cast<double>(end_ns - begin_ns) * 1e-9; }
  // The mean angular rate over the interval; zero when it spans no time.
  cv::Vec3d mean_rate_rad_s() const {
    return end_ns > begin_ns ? rotation_rad * (1.0 / span_s()) : cv::Vec3d();
  }
};

}  // namespace stepguard
