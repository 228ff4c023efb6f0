#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace stepguard::scenegen {

// A procedural grey texture anchored to world coordinates (metres), so both cameras see
// the same surface: value noise from 6 mm to about 0.4 m periods with sparse speckles,
// in a periodic 0.77 m tile (small enough to stay in cache), plus the same tile rotated and 5.7
// times larger for the coarse variation (and so that the repetition never lines up). Zero mean,
// unit standard deviation; band-limited so that 2x2 rays per pixel at the default mount do not
// alias.
class Texture {
 public:
  explicit Texture(std::uint64_t seed);

  // The texture at surface coordinates (u, v) in metres. Inline: it runs for every ray.
  double at(double u_m, double v_m) const {
    const double u = u_m * (1.0 / kTexelM);
    const double v = v_m * (1.0 / kTexelM);
    const double fine = bilinear(u, v);
    const double cu = (cos_ * u - sin_ * v) * (1.0 / kCoarseScale) + 313.7;
    const double cv = (sin_ * u + cos_ * v) * (1.0 / kCoarseScale) + 171.3;
    return (fine + kCoarseWeight * bilinear(cu, cv)) * norm_;
  }

  static constexpr double kTexelM = 0.0015;

 private:
  static constexpr int kSize = 512;  // a power of two: wrapping is a mask
  static constexpr double kCoarseScale = 5.7;
  static constexpr double kCoarseAngle = 0.61;  // radians: the two layers never line up
  static constexpr double kCoarseWeight = 0.7;

  // Bilinear lookup in the periodic tile, (u, v) in texels.
  double bilinear(double u, double v) const {
    // Shifted positive so that truncation is floor (std::floor is a library call on the
    // x86-64 baseline); the shift, 2^36, is a multiple of the tile and keeps 1/65536 texel.
    constexpr double kShift = 68719476736.0;
    const double su = u + kShift;
    const double sv = v + kShift;
    const auto iu = static_cast<std::int64_t>(su);
    const auto iv = static_cast<std::int64_t>(sv);
    const double au = su - static_cast<double>(iu);
    const double av = sv - static_cast<double>(iv);
    constexpr std::int64_t kMask = kSize - 1;
    const auto u0 = static_cast<std::size_t>(iu & kMask);
    const auto u1 = static_cast<std::size_t>((iu + 1) & kMask);
    const auto v0 = static_cast<std::size_t>(iv & kMask) * kSize;
    const auto v1 = static_cast<std::size_t>((iv + 1) & kMask) * kSize;
    const double a = static_cast<double>(tile_[v0 + u0]);
    const double b = static_cast<double>(tile_[v0 + u1]);
    const double c = static_cast<double>(tile_[v1 + u0]);
    const double d = static_cast<double>(tile_[v1 + u1]);
    const double top = a + (b - a) * au;
    const double bottom = c + (d - c) * au;
    return top + (bottom - top) * av;
  }

  double cos_;
  double sin_;
  double norm_;
  std::vector<float> tile_;
};

}  // namespace stepguard::scenegen
