#pragma once

namespace stepguard {

// Parameters of ground tracking: the Kalman filter over the camera's height, tilt and roll
// that fuses the per-frame fits (GroundFitParams) with the motion model (GaitParams).
struct GroundTrackerParams {
  bool enabled = true;              // off: every frame uses the configured mount
  double height_noise_m = 0.005;    // standard deviation of one fit's height
  double angle_noise_deg = 0.5;     // of one fit's tilt and roll
  double height_accel_mps2 = 1.0;   // walking's vertical acceleration (process noise)
  double angle_accel_dps2 = 150.0;  // walking's angular acceleration (process noise)
  double rate_decay_s = 0.3;        // a rate is forgotten over this time (no long extrapolation)
  double gate_sigma = 4.0;    // a fit further than this many sigma is a jump walking cannot make
  double lost_after_s = 1.0;  // no usable fit for this long: lost, back to the mount
  // A fit whose RMS residual exceeds this many times the typical residual of the fits
  // fused so far is a plane straddling two levels (the floor and the one beyond a shallow
  // curb, tilted to pass between them): rejected. 0 turns the test off.
  double max_residual_ratio = 2.5;
  // The level beyond an edge must never become the floor (docs/ground-tracking.md, "The one
  // rule"). The fit's height at the camera is held to the mount (GroundFitParams::
  // max_height_change_m); a plane through the level below, tilted, can pass that at the
  // camera and still sit a step down where the floor is seen. So a fit is also refused when
  // - its tilt or roll is further than attitude_tolerance_deg from the gyroscope's or the
  //   gait model's prediction: walking's swing and bumps are in those predictions, and what
  //   is not (a fit's noise, a bump the gait model misses, a ramp entered under the region
  //   a little at a time) stays within it. Without either (the last estimate held) the
  //   tolerance grows by attitude_rate_dps for each second since the last fused fit, as fast
  //   as walking turns the rig (+-5 deg at 1.8 Hz peaks at 57 deg/s);
  // - the floor right in front of the user's feet lies further than near_floor_tolerance_m
  //   from it (GroundFit::near_offset_m), or that floor's own plane is tilted or rolled
  //   against it by more than attitude_tolerance_deg and three of its standard errors
  //   (GroundFit::near_floor): the floor the user stands on must continue into any plane
  //   taken for it.
  // 0 turns a test off.
  double attitude_tolerance_deg = 4.0;
  double attitude_rate_dps = 60.0;
  double near_floor_tolerance_m = 0.03;
  bool use_gait = true;  // predict tilt and roll with the gait model while walking
  // With a gyroscope's samples on the frames (GyroInterval), tilt and roll are predicted by
  // integrating it instead, and its bias on each axis is estimated from the fits.
  bool use_gyro = true;
  double gyro_noise_dps = 1.0;        // error of one interval's mean rate (noise, scale, sync)
  double gyro_bias_sigma_dps = 3.0;   // how far off an uncalibrated gyroscope's bias can be
  double gyro_bias_drift_dps = 0.05;  // how far the bias wanders in a second (random walk)
};

}  // namespace stepguard
