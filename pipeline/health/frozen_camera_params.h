#pragma once

namespace stepguard {

// When a camera counts as frozen: a stuck sensor or driver that keeps delivering the same
// image. A real sensor never gives two identical frames (its read noise alone changes every
// pixel's last bits), and a moving rig never gives two near-identical ones.
struct FrozenCameraParams {
  double same_change_grey = 0.05;  // mean absolute change below this: the same image again
  double moving_after_s = 0.5;     // the same image while the rig moves this long: frozen
  double still_after_s = 5.0;      // exactly the same image this long, moving or not: frozen
  double moving_rate_dps = 10.0;   // the gyroscope turning faster than this: the rig moves
};

}  // namespace stepguard
