#include "tools/scenegen/texture.h"

#include <cmath>
#include <cstddef>
#include <random>

namespace stepguard::scenegen {

namespace {

// Uniform in [0, 1) from a standardised engine, so tiles are the same on every platform
// (std::uniform_real_distribution is not specified bit for bit).
double uniform(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

// Quintic fade: C2 at cell borders, so the noise has no creases for the matcher to lock on.
double fade(double t) {
  return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

std::size_t wrap(long long i, int n) {
  return static_cast<std::size_t>(((i % n) + n) % n);
}

}  // namespace

Texture::Texture(std::uint64_t seed)
    : cos_(std::cos(kCoarseAngle)),
      sin_(std::sin(kCoarseAngle)),
      norm_(1.0 / std::sqrt(1.0 + kCoarseWeight * kCoarseWeight)) {
  const std::size_t n = kSize;
  std::vector<double> acc(n * n, 0.0);
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 0x5EED);

  // Value noise octaves with equal amplitude per octave: a roughly flat spectrum per
  // octave gives every image scale (640 down to 102 columns) something to match.
  for (int period = 4; period <= 256; period *= 2) {
    const int cells = kSize / period;
    std::vector<double> lattice(static_cast<std::size_t>(cells * cells));
    for (double& value : lattice) {
      value = uniform(rng) * 2.0 - 1.0;
    }
    for (int y = 0; y < kSize; ++y) {
      const int cy = y / period;
      const double fy = fade(static_cast<double>(y % period) / period);
      const std::size_t r0 = static_cast<std::size_t>(cy * cells);
      const std::size_t r1 = static_cast<std::size_t>(((cy + 1) % cells) * cells);
      for (int x = 0; x < kSize; ++x) {
        const int cx = x / period;
        const double fx = fade(static_cast<double>(x % period) / period);
        const std::size_t c0 = static_cast<std::size_t>(cx);
        const std::size_t c1 = static_cast<std::size_t>((cx + 1) % cells);
        const double top = lattice[r0 + c0] + (lattice[r0 + c1] - lattice[r0 + c0]) * fx;
        const double bottom = lattice[r1 + c0] + (lattice[r1 + c1] - lattice[r1 + c0]) * fx;
        acc[static_cast<std::size_t>(y) * n + static_cast<std::size_t>(x)] +=
            top + (bottom - top) * fy;
      }
    }
  }

  // Sparse speckles (grit, stains): small Gaussian dots, light or dark.
  const int speckles = kSize * kSize / 400;
  constexpr int kRadius = 4;
  constexpr double kSigma = 1.3;
  for (int i = 0; i < speckles; ++i) {
    const double px = uniform(rng) * kSize;
    const double py = uniform(rng) * kSize;
    const double amplitude = (uniform(rng) < 0.5 ? -1.0 : 1.0) * (0.8 + 0.8 * uniform(rng));
    const long long ix = static_cast<long long>(px);
    const long long iy = static_cast<long long>(py);
    for (long long dy = -kRadius; dy <= kRadius; ++dy) {
      for (long long dx = -kRadius; dx <= kRadius; ++dx) {
        const double ex = static_cast<double>(ix + dx) + 0.5 - px;
        const double ey = static_cast<double>(iy + dy) + 0.5 - py;
        acc[wrap(iy + dy, kSize) * n + wrap(ix + dx, kSize)] +=
            amplitude * std::exp(-(ex * ex + ey * ey) / (2.0 * kSigma * kSigma));
      }
    }
  }

  double mean = 0.0;
  for (double v : acc) {
    mean += v;
  }
  mean /= static_cast<double>(acc.size());
  double var = 0.0;
  for (double v : acc) {
    var += (v - mean) * (v - mean);
  }
  const double inv_std = 1.0 / std::sqrt(var / static_cast<double>(acc.size()));
  tile_.resize(acc.size());
  for (std::size_t i = 0; i < acc.size(); ++i) {
    tile_[i] = static_cast<float>((acc[i] - mean) * inv_std);
  }
}

}  // namespace stepguard::scenegen
