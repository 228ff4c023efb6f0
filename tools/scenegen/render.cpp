#include "tools/scenegen/render.h"

#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace stepguard::scenegen {

namespace {

constexpr double kTreadShade = 0.55;  // treads face the light a little more than risers
constexpr double kRiserShade = 0.42;
constexpr double kBoxTopShade = 0.62;  // boxes are lighter than the floor, their sides darker
constexpr double kBoxSideShade = 0.36;
constexpr double kTextureGain = 0.25;  // texture std as a share of the mean brightness
constexpr double kNoSurface = 0.7;     // a ray that meets nothing (above the horizon)
constexpr double kOverexposed = 4.0;   // far beyond white: stays 255 through blur and noise

// The texture depends on the seed only; renderers of one scene share it.
std::shared_ptr<const Texture> texture_for_seed(std::uint64_t seed) {
  static std::mutex mutex;
  static std::map<std::uint64_t, std::shared_ptr<const Texture>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(seed);
  if (it != cache.end()) {
    return it->second;
  }
  if (cache.size() >= 4) {
    cache.clear();
  }
  auto texture = std::make_shared<const Texture>(seed);
  cache.emplace(seed, texture);
  return texture;
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

bool inside(const Region& region, double a, double b) {
  return a >= region.x0 && a <= region.x1 && b >= region.y0 && b <= region.y1;
}

}  // namespace

Renderer::Renderer(const Scene& scene)
    : scene_(scene), terrain_(scene.edges), texture_(texture_for_seed(scene.seed)) {
  validate(scene_);
  for (const Box& box : scene_.boxes) {
    box_base_y_.push_back(terrain_.height_at((box.x0 + box.x1) / 2.0, (box.z0 + box.z1) / 2.0));
  }
}

Hit Renderer::cast_scene(const Terrain::Origin& origin, const Vec3& dir) const {
  Hit hit = terrain_.cast_from(origin, dir);
  const Vec3& o = origin.point;
  for (std::size_t i = 0; i < scene_.boxes.size(); ++i) {
    const Box& box = scene_.boxes[i];
    // Slab test: the ray is inside the box between the latest entry and the earliest exit.
    double t_in = 0.0, t_out = hit.surface == Surface::kNone ? 1.0e4 : hit.t;
    BoxFace face = BoxFace::kTop;
    bool missed = false;
    const auto slab = [&](double origin_c, double dir_c, double lo, double hi, BoxFace side) {
      if (std::abs(dir_c) < 1e-12) {
        missed = missed || origin_c < lo || origin_c > hi;
        return;
      }
      double a = (lo - origin_c) / dir_c, b = (hi - origin_c) / dir_c;
      if (a > b) {
        std::swap(a, b);
      }
      if (a > t_in) {
        t_in = a;
        face = side;
      }
      t_out = std::min(t_out, b);
    };
    slab(o.x, dir.x, box.x0, box.x1, BoxFace::kSideX);
    slab(o.z, dir.z, box.z0, box.z1, BoxFace::kSideZ);
    slab(o.y, dir.y, box_base_y_[i], box_base_y_[i] + box.height_m, BoxFace::kTop);
    if (missed || t_in <= 0.0 || t_in >= t_out) {
      continue;  // a camera inside a box sees through it
    }
    hit.surface = Surface::kBox;
    hit.t = t_in;
    hit.point = {o.x + t_in * dir.x, o.y + t_in * dir.y, o.z + t_in * dir.z};
    hit.face = face;
  }
  return hit;
}

CameraPose Renderer::pose_at(double x_m, double z_m) const {
  return {{x_m, terrain_.height_at(x_m, z_m) + scene_.rig.camera_height_m, z_m},
          scene_.rig.tilt_deg,
          0.0};
}

Renderer::Axes Renderer::axes_of(const CameraPose& pose) {
  // Unrolled: x = (1, 0, 0), image down y = (0, -cos, -sin), optical axis z = (0, -sin, cos);
  // the roll turns x and y about z.
  const double tilt = pose.tilt_deg * std::numbers::pi / 180.0;
  const double roll = pose.roll_deg * std::numbers::pi / 180.0;
  const Vec3 x0{1.0, 0.0, 0.0}, y0{0.0, -std::cos(tilt), -std::sin(tilt)};
  const double c = std::cos(roll), s = std::sin(roll);
  return {{c * x0.x + s * y0.x, c * x0.y + s * y0.y, c * x0.z + s * y0.z},
          {-s * x0.x + c * y0.x, -s * x0.y + c * y0.y, -s * x0.z + c * y0.z},
          {0.0, -std::sin(tilt), std::cos(tilt)}};
}

Vec3 Renderer::ray_dir(const Axes& axes, double u, double v) const {
  // The direction's optical-axis component is 1, so a hit's t is its depth.
  const double xn = (u - scene_.rig.cx()) / scene_.rig.focal_px;
  const double yn = (v - scene_.rig.cy()) / scene_.rig.focal_px;
  return {xn * axes.x.x + yn * axes.y.x + axes.z.x, xn * axes.x.y + yn * axes.y.y + axes.z.y,
          xn * axes.x.z + yn * axes.y.z + axes.z.z};
}

Hit Renderer::cast_pixel(const CameraPose& pose, double u, double v, bool right_camera) const {
  const Axes axes = axes_of(pose);
  Vec3 origin = pose.position;
  if (right_camera) {
    origin.x += scene_.rig.baseline_m * axes.x.x;
    origin.y += scene_.rig.baseline_m * axes.x.y;
    origin.z += scene_.rig.baseline_m * axes.x.z;
  }
  return cast_scene(terrain_.origin(origin), ray_dir(axes, u, v));
}

double Renderer::radiance(const Hit& hit, double u_frac, double v_frac) const {
  if (hit.surface == Surface::kNone) {
    return kNoSurface;
  }
  const RenderOptions& options = scene_.render;
  for (const Region& region : options.overexposed) {
    if (region.space == RegionSpace::kWorld ? inside(region, hit.point.x, hit.point.z)
                                            : inside(region, u_frac, v_frac)) {
      return kOverexposed;
    }
  }
  double contrast = options.texture_contrast;
  for (const Region& region : options.low_texture) {
    if (region.space == RegionSpace::kWorld ? inside(region, hit.point.x, hit.point.z)
                                            : inside(region, u_frac, v_frac)) {
      contrast *= region.factor;
    }
  }
  // Treads are textured over world (x, z), risers over (along the edge, y); the offsets
  // keep a riser from repeating the tread that meets it.
  if (hit.surface == Surface::kTread) {
    return kTreadShade * (1.0 + kTextureGain * contrast * texture_->at(hit.point.x, hit.point.z));
  }
  if (hit.surface == Surface::kBox) {
    // Each face textured over its own two axes, offset from the floor's texture.
    switch (hit.face) {
      case BoxFace::kTop:
        return kBoxTopShade * (1.0 + kTextureGain * contrast *
                                         texture_->at(hit.point.x + 71.3, hit.point.z + 5.9));
      case BoxFace::kSideX:
        return kBoxSideShade * (1.0 + kTextureGain * contrast *
                                          texture_->at(hit.point.z + 19.7, hit.point.y + 43.1));
      case BoxFace::kSideZ:
        return kBoxSideShade * (1.0 + kTextureGain * contrast *
                                          texture_->at(hit.point.x + 53.5, hit.point.y + 29.3));
    }
  }
  return kRiserShade *
         (1.0 + kTextureGain * contrast * texture_->at(hit.riser_u + 37.1, hit.point.y + 11.3));
}

void Renderer::render_rows(const CameraPose& pose, int row_begin, int row_end, cv::Mat& left,
                           cv::Mat& right, cv::Mat& disparity) const {
  const Rig& rig = scene_.rig;
  const int n = scene_.render.supersample;
  const double step = 1.0 / n;
  const double weight = 1.0 / (n * n);
  const double fb = rig.focal_px * rig.baseline_m;
  const Terrain::Origin origin_left = terrain_.origin(pose.position);
  const Axes axes = axes_of(pose);
  const Terrain::Origin origin_right = terrain_.origin(
      {pose.position.x + rig.baseline_m * axes.x.x, pose.position.y + rig.baseline_m * axes.x.y,
       pose.position.z + rig.baseline_m * axes.x.z});
  const double inv_w = 1.0 / rig.width;
  const double inv_h = 1.0 / rig.height;
  for (int v = row_begin; v < row_end; ++v) {
    float* out_left = left.ptr<float>(v);
    float* out_right = right.ptr<float>(v);
    float* out_disp = disparity.ptr<float>(v);
    for (int u = 0; u < rig.width; ++u) {
      double sum_left = 0.0;
      double sum_right = 0.0;
      for (int j = 0; j < n; ++j) {
        const double sv = v - 0.5 + (j + 0.5) * step;
        for (int i = 0; i < n; ++i) {
          const double su = u - 0.5 + (i + 0.5) * step;
          const Vec3 dir = ray_dir(axes, su, sv);
          const double uf = (su + 0.5) * inv_w;
          const double vf = (sv + 0.5) * inv_h;
          sum_left += radiance(cast_scene(origin_left, dir), uf, vf);
          sum_right += radiance(cast_scene(origin_right, dir), uf, vf);
        }
      }
      out_left[u] = static_cast<float>(sum_left * weight);
      out_right[u] = static_cast<float>(sum_right * weight);
      const Hit centre = cast_scene(origin_left, ray_dir(axes, u, v));
      out_disp[u] = centre.surface == Surface::kNone ? 0.0f : static_cast<float>(fb / centre.t);
    }
  }
}

cv::Mat Renderer::finish(const cv::Mat& radiance, std::uint64_t noise_seed) const {
  const RenderOptions& options = scene_.render;
  cv::Mat blurred = radiance;
  // Optics blur the scene before the sensor clips it, and noise comes after the optics.
  if (options.blur_sigma_px > 0.0) {
    cv::GaussianBlur(radiance, blurred, cv::Size(0, 0), options.blur_sigma_px, 0.0,
                     cv::BORDER_REFLECT);
  }
  cv::Mat grey;
  blurred.convertTo(grey, CV_32F, 255.0);
  if (options.noise_sigma > 0.0) {
    cv::Mat noise(grey.size(), CV_32F);
    cv::RNG rng(noise_seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options.noise_sigma);
    grey += noise;
  }
  cv::Mat out;
  grey.convertTo(out, CV_8U);  // rounds and saturates: over-exposure reads 255
  return out;
}

StereoPair Renderer::render(const CameraPose& pose, std::uint64_t frame) const {
  const Rig& rig = scene_.rig;
  cv::Mat left(rig.height, rig.width, CV_32F);
  cv::Mat right(rig.height, rig.width, CV_32F);
  StereoPair pair;
  pair.disparity.create(rig.height, rig.width, CV_32F);
  // Rows are independent and each is computed the same way whatever the split, so the
  // output does not depend on the number of threads.
  cv::parallel_for_(cv::Range(0, rig.height), [&](const cv::Range& range) {
    render_rows(pose, range.start, range.end, left, right, pair.disparity);
  });
  const std::uint64_t base = splitmix64(scene_.seed ^ splitmix64(frame));
  pair.left = finish(left, splitmix64(base ^ 0x1EF7ull));
  pair.right = finish(right, splitmix64(base ^ 0x5167ull));
  return pair;
}

StereoPair render_pair(const Scene& scene, const CameraPose& pose, std::uint64_t frame) {
  return Renderer(scene).render(pose, frame);
}

}  // namespace stepguard::scenegen
