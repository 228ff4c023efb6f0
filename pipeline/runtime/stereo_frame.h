#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "pipeline/ground/gyro_interval.h"

namespace stepguard {

// One synchronised stereo pair as a source delivers it: 8-bit greyscale at the recorded
// resolution, with its capture timestamp. The images are owned by a preallocated queue
// slot and reused frame after frame. A depth camera delivers the depth image instead of
// the right view, registered to the left (grey) view, which it may leave empty.
struct StereoFrame {
  std::uint64_t index = 0;     // position in the source's stream (row of the recording)
  std::int64_t t_ns = 0;       // sensor timestamp of the left image
  std::int64_t t_mono_ns = 0;  // CLOCK_MONOTONIC when the pair was captured (or replayed)
  cv::Mat left;
  cv::Mat right;
  cv::Mat depth;                   // depth cameras: CV_16U, 0 = no reading; empty for stereo
  double depth_units_per_m = 0.0;  // readings per metre (TUM RGB-D 5000, OpenNI2 1000)
  GyroInterval gyro;               // the IMU's rotation since the previous frame, if any
};

}  // namespace stepguard
