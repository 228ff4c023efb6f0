#pragma once

#include <string>

namespace stepguard {

// A depth camera (TUM RGB-D sequences, OpenNI2 sensors): its pinhole model at the size it
// is stated for, the units of a replayed sequence's readings, and the OpenNI2 device to
// open. A live depth camera's loss follows camera.frame_timeout_s and reopen_max_s.
struct DepthParams {
  std::string device;       // OpenNI2 device URI; empty = the first one found
  int width_px = 640;       // the size the intrinsics are given for, the frames' size, and the
  int height_px = 480;      // OpenNI2 mode asked
  double fps = 30.0;        // OpenNI2 mode asked
  double focal_px = 525.0;  // pinhole focal length at width_px x height_px (square pixels)
  double cx_px = 319.5;     // principal point at width_px x height_px
  double cy_px = 239.5;
  double units_per_m = 5000.0;     // readings per metre of a replayed sequence's PNGs (TUM: 5000)
  double rgb_tolerance_ms = 20.0;  // a replayed depth frame's grey image is the nearest rgb
                                   // frame this close (TUM's associate.py: 20 ms)
};

}  // namespace stepguard
