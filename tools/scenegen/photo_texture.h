#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace stepguard::scenegen {

// A real photograph as a surface texture (issue 23: real textures, not only the procedural
// one): read in grey, its shading (the photograph's own light, not the surface's) taken
// out with a wide blur, and tiled over the world mirrored, so no seam appears where one
// copy meets the next. Unlike Texture it keeps the photograph's own contrast: its values
// are the relative brightness about the mean (0.1: 10 % brighter), so a carpet stays as
// faint as it is.
class PhotoTexture {
 public:
  // crop_px: [x, y, width, height] of the image to use, or empty for all of it. Throws
  // SceneError when the image cannot be read, the crop leaves it, or it is under 16 x 16.
  PhotoTexture(const std::string& path, const std::vector<int>& crop_px, double m_per_px);

  // The relative brightness at surface coordinates (u, v) in metres, bilinear.
  double at(double u_m, double v_m) const {
    const double u = u_m * inv_m_per_px_;
    const double v = v_m * inv_m_per_px_;
    // Shifted positive so that truncation is floor (the shift only moves the photograph).
    constexpr double kShift = 1048576.0;
    const double su = u + kShift;
    const double sv = v + kShift;
    const auto iu = static_cast<std::int64_t>(su);
    const auto iv = static_cast<std::int64_t>(sv);
    const double au = su - static_cast<double>(iu);
    const double av = sv - static_cast<double>(iv);
    const std::size_t c0 = mirror(iu, width_), c1 = mirror(iu + 1, width_);
    const std::size_t r0 = mirror(iv, height_) * width_, r1 = mirror(iv + 1, height_) * width_;
    const double a = pixels_[r0 + c0], b = pixels_[r0 + c1];
    const double c = pixels_[r1 + c0], d = pixels_[r1 + c1];
    const double top = a + (b - a) * au;
    const double bottom = c + (d - c) * au;
    return top + (bottom - top) * av;
  }

  int width() const { return static_cast<int>(width_); }
  int height() const { return static_cast<int>(height_); }

 private:
  // i folded into 0..n-1, mirrored at each end (period 2n).
  static std::size_t mirror(std::int64_t i, std::size_t n) {
    const auto period = static_cast<std::int64_t>(2 * n);
    const std::int64_t k = i % period;
    return static_cast<std::size_t>(k < static_cast<std::int64_t>(n) ? k : period - 1 - k);
  }

  std::size_t width_ = 0;
  std::size_t height_ = 0;
  double inv_m_per_px_ = 0.0;
  std::vector<float> pixels_;
};

}  // namespace stepguard::scenegen
