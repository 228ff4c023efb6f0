#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "alerts/audio_params.h"
#include "pipeline/hazards/hazard_report.h"

namespace stepguard {

// One beep: a sine with raised-cosine attack and release, so it starts and ends without
// a click, placed between the ears by constant-power panning.
struct Tone {
  double frequency_hz = 880.0;
  double duration_s = 0.08;
  double amplitude = 0.5;  // peak, share of full scale
  double pan = 0.0;        // -1 left ear only, 0 both, +1 right ear only
  double ramp_s = 0.006;   // attack and release
};

// Left and right gains of a pan position (constant power: gl^2 + gr^2 = 1).
struct PanGains {
  double left = 0.0;
  double right = 0.0;
};
PanGains pan_gains(double pan);

// Stereo frames a tone lasts at a sample rate.
std::size_t tone_frames(const Tone& tone, int sample_rate_hz);

// Writes the tone as interleaved S16 stereo into the start of `stereo` (which must hold
// tone_frames() frames); returns the frames written. Allocates nothing.
std::size_t render_tone(const Tone& tone, int sample_rate_hz, std::span<std::int16_t> stereo);

// Copies a mono phrase to interleaved stereo, both ears, scaled to `amplitude` of its own
// peak relative to full scale; returns the frames written (limited by `stereo`).
std::size_t render_phrase(std::span<const std::int16_t> mono, double amplitude,
                          std::span<std::int16_t> stereo);

// The beep of a hazard at distance_m (navigation-assistance-rgbd.txt, section 6): pitch
// rises linearly from far_tone_hz at the safety distance (or an unknown distance) to
// near_tone_hz at the user's feet.
double beep_pitch_hz(const AudioParams& params, double distance_m);

// Where a hazard on `side` sounds: in that ear, not only in it, so one ear still hears it.
double side_pan(Side side);

}  // namespace stepguard
