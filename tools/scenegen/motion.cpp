#include "tools/scenegen/motion.h"

#include <cmath>
#include <numbers>

#include "tools/scenegen/labels.h"

namespace stepguard::scenegen {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// The share of the second around t_s during which the walker moves: a fade of the stride
// motion over half a second either side of a start or a stop.
double walking_share(const Walk& walk, double t_s) {
  constexpr int kSamples = 10;
  constexpr double kStep = 0.1;
  int moving = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double t = t_s - 0.5 + (i + 0.5) * kStep;
    moving += walk_z_at(walk, t + 0.5 * kStep) > walk_z_at(walk, t - 0.5 * kStep) + 1e-9;
  }
  return static_cast<double>(moving) / kSamples;
}

}  // namespace

MotionOffset motion_at(const Scene& scene, double t_s) {
  const Motion& m = scene.motion;
  MotionOffset offset;
  const double share = walking_share(scene.walk, t_s);
  const double stride = kTwoPi * m.stride_hz * t_s;
  offset.tilt_deg = share * m.pitch_amplitude_deg * std::sin(2.0 * stride);
  offset.roll_deg = share * m.roll_amplitude_deg * std::sin(stride);
  offset.height_m = share * m.bob_amplitude_m * std::sin(2.0 * stride + 0.5 * std::numbers::pi);
  if (m.bump_every_s > 0.0 && share > 0.0) {
    const double since = std::fmod(t_s, m.bump_every_s);
    if (since < m.bump_s) {
      offset.tilt_deg += m.bump_pitch_deg * std::sin(std::numbers::pi * since / m.bump_s);
    }
  }
  return offset;
}

}  // namespace stepguard::scenegen
