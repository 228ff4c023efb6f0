#include "alerts/tone.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace stepguard {

PanGains pan_gains(double pan) {
  const double angle = (std::clamp(pan, -1.0, 1.0) + 1.0) * std::numbers::pi / 4.0;
  return {std::cos(angle), std::sin(angle)};
}

std::size_t tone_frames(const Tone& tone, int sample_rate_hz) {
  return static_cast<std::size_t>(std::lround(std::max(0.0, tone.duration_s) * sample_rate_hz));
}

std::size_t render_tone(const Tone& tone, int sample_rate_hz, std::span<std::int16_t> stereo) {
  const std::size_t frames = std::min(tone_frames(tone, sample_rate_hz), stereo.size() / 2);
  const PanGains gains = pan_gains(tone.pan);
  const double peak = std::clamp(tone.amplitude, 0.0, 1.0) * 32767.0;
  const double step = 2.0 * std::numbers::pi * tone.frequency_hz / sample_rate_hz;
  const auto ramp = static_cast<double>(
      std::min<std::size_t>(frames / 2, static_cast<std::size_t>(tone.ramp_s * sample_rate_hz)));
  for (std::size_t i = 0; i < frames; ++i) {
    const auto t = static_cast<double>(i);
    const double from_end = static_cast<double>(frames - 1 - i);
    double envelope = 1.0;
    if (ramp > 0.0 && std::min(t, from_end) < ramp) {
      envelope = 0.5 - 0.5 * std::cos(std::numbers::pi * std::min(t, from_end) / ramp);
    }
    const double s = peak * envelope * std::sin(step * t);
    stereo[2 * i] = static_cast<std::int16_t>(std::lround(s * gains.left));
    stereo[2 * i + 1] = static_cast<std::int16_t>(std::lround(s * gains.right));
  }
  return frames;
}

std::size_t render_phrase(std::span<const std::int16_t> mono, double amplitude,
                          std::span<std::int16_t> stereo) {
  int peak = 1;
  for (const std::int16_t s : mono) {
    peak = std::max(peak, std::abs(static_cast<int>(s)));
  }
  const double gain = std::clamp(amplitude, 0.0, 1.0) * 32767.0 / peak;
  const std::size_t frames = std::min(mono.size(), stereo.size() / 2);
  for (std::size_t i = 0; i < frames; ++i) {
    const auto s = static_cast<std::int16_t>(std::lround(mono[i] * gain));
    stereo[2 * i] = s;
    stereo[2 * i + 1] = s;
  }
  return frames;
}

double beep_pitch_hz(const AudioParams& params, double distance_m) {
  if (!(distance_m >= 0.0) || distance_m >= params.safety_distance_m) {
    return params.far_tone_hz;
  }
  const double nearness = 1.0 - distance_m / params.safety_distance_m;
  return params.far_tone_hz + (params.near_tone_hz - params.far_tone_hz) * nearness;
}

double side_pan(Side side) {
  switch (side) {
    case Side::kLeft:
      return -0.8;
    case Side::kRight:
      return 0.8;
    default:
      return 0.0;
  }
}

}  // namespace stepguard
