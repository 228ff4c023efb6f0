#pragma once

namespace stepguard {

// A depth camera (TUM RGB-D sequences): its pinhole model at the size it is stated for,
// and the units of its readings.
struct DepthParams {
  int width_px = 640;  // the size the intrinsics are given for, and the frames must have
  int height_px = 480;
  double focal_px = 525.0;  // pinhole focal length at width_px x height_px (square pixels)
  double cx_px = 319.5;     // principal point at width_px x height_px
  double cy_px = 239.5;
  double units_per_m = 5000.0;     // readings per metre of a replayed sequence's PNGs (TUM: 5000)
  double rgb_tolerance_ms = 20.0;  // a replayed depth frame's grey image is the nearest rgb
                                   // frame this close (TUM's associate.py: 20 ms)
};

}  // namespace stepguard
