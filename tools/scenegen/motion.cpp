#include "tools/scenegen/motion.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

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

// The trace at t_s, looping over its length, linearly interpolated.
MotionSample trace_at(const std::vector<MotionSample>& trace, double t_s) {
  const double start = trace.front().t_s;
  const double length = trace.back().t_s - start;
  const double t = start + (length > 0.0 ? std::fmod(std::max(0.0, t_s), length) : 0.0);
  const auto after = std::lower_bound(trace.begin(), trace.end(), t,
                                      [](const MotionSample& s, double v) { return s.t_s < v; });
  if (after == trace.begin()) {
    return *after;
  }
  if (after == trace.end()) {
    return trace.back();
  }
  const MotionSample& a = *(after - 1);
  const double w = (t - a.t_s) / (after->t_s - a.t_s);
  return {t, a.tilt_deg + w * (after->tilt_deg - a.tilt_deg),
          a.roll_deg + w * (after->roll_deg - a.roll_deg)};
}

}  // namespace

std::vector<MotionSample> read_motion_trace(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw SceneError(path + ": cannot open the motion trace");
  }
  std::vector<MotionSample> trace;
  std::string row;
  for (int line = 1; std::getline(in, row); ++line) {
    if (row.empty() || row[0] == '#') {
      continue;
    }
    std::istringstream cells(row);
    MotionSample s;
    char c1 = 0, c2 = 0;
    cells >> s.t_s >> c1 >> s.tilt_deg >> c2 >> s.roll_deg;
    if (!cells || c1 != ',' || c2 != ',' || !std::isfinite(s.t_s) || !std::isfinite(s.tilt_deg) ||
        !std::isfinite(s.roll_deg) || std::abs(s.tilt_deg) > 45.0 || std::abs(s.roll_deg) > 45.0) {
      throw SceneError(path + ":" + std::to_string(line) +
                       ": expected t_s,tilt_deg,roll_deg (angles within 45 degrees)");
    }
    if (!trace.empty() && s.t_s <= trace.back().t_s) {
      throw SceneError(path + ":" + std::to_string(line) + ": times must rise");
    }
    trace.push_back(s);
  }
  if (trace.size() < 2) {
    throw SceneError(path + ": a motion trace needs at least two rows");
  }
  return trace;
}

MotionOffset motion_at(const Scene& scene, double t_s) {
  const Motion& m = scene.motion;
  MotionOffset offset;
  const double share = walking_share(scene.walk, t_s);
  const double stride = kTwoPi * m.stride_hz * t_s;
  if (m.trace.empty()) {
    offset.tilt_deg = share * m.pitch_amplitude_deg * std::sin(2.0 * stride);
    offset.roll_deg = share * m.roll_amplitude_deg * std::sin(stride);
  } else {
    const MotionSample s = trace_at(m.trace, t_s);
    offset.tilt_deg = share * s.tilt_deg;
    offset.roll_deg = share * s.roll_deg;
  }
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
