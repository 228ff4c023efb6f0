#pragma once

namespace stepguard {

// Parameters of the walking-rhythm model (robotic-sensing-partially-sighted.txt, section
// 2.2): each rotation is one sinusoid, C = A cos(theta) + D (eq. 1), with pitch at
// pitch_harmonic times the roll's frequency (the paper's f_pitch = 2 f_roll on a body).
struct GaitParams {
  double window_s = 4.0;             // the rhythm is read from this much of the recent motion
  double min_frequency_hz = 0.6;     // slowest roll (stride) frequency looked for
  double max_frequency_hz = 1.4;     // fastest
  double frequency_step_hz = 0.02;   // search grid, refined by a parabola through the best
  int pitch_harmonic = 2;            // pitch frequency over roll frequency
  double min_explained_share = 0.5;  // the rhythm must explain this share of the motion
  double still_amplitude_deg = 0.4;  // motion below this (standard deviation) is standing still
  double fit_interval_s = 0.05;      // the rhythm is re-read at most this often
  double max_rate_hz = 200.0;        // fastest sample stream (sizes the window's buffer)
};

}  // namespace stepguard
