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
constexpr double kNoSurface = 0.7;    // a ray that meets nothing (above the horizon)
constexpr double kOverexposed = 4.0;  // far beyond white: stays 255 through blur and noise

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

// A view's fixed pattern: each pixel's gain (vignetting, PRNU) and offset (DSNU), drawn
// once from the scene's seed, as a real sensor's is the same in every frame. Empty: none.
void fixed_pattern(const Rig& rig, const ViewImpairment& view, std::uint64_t seed, cv::Mat& gain,
                   cv::Mat& offset) {
  if (view.vignetting > 0.0 || view.prnu > 0.0) {
    gain.create(rig.height, rig.width, CV_32F);
    cv::RNG rng(seed);
    const double corner2 = rig.cx() * rig.cx() + rig.cy() * rig.cy();
    for (int v = 0; v < rig.height; ++v) {
      float* row = gain.ptr<float>(v);
      for (int u = 0; u < rig.width; ++u) {
        // A quadratic fall-off to the corners: cos^4's first term, for a lens of moderate
        // field.
        const double du = u - rig.cx(), dv = v - rig.cy();
        const double shade = 1.0 - view.vignetting * (du * du + dv * dv) / corner2;
        row[u] = static_cast<float>(shade * (1.0 + view.prnu * rng.gaussian(1.0)));
      }
    }
  }
  if (view.dsnu_grey > 0.0) {
    offset.create(rig.height, rig.width, CV_32F);
    cv::RNG rng(splitmix64(seed ^ 0xD5ull));
    rng.fill(offset, cv::RNG::NORMAL, 0.0, view.dsnu_grey);
  }
}

}  // namespace

Renderer::Renderer(const Scene& scene)
    : scene_(scene), terrain_(scene.edges), texture_(texture_for_seed(scene.seed)) {
  validate(scene_);
  for (const Box& box : scene_.boxes) {
    box_base_y_.push_back(terrain_.height_at((box.x0 + box.x1) / 2.0, (box.z0 + box.z1) / 2.0));
  }
  const Impairments& impairments = scene_.impairments;
  if (!impairments.texture_image.empty()) {
    photo_ = std::make_shared<const PhotoTexture>(
        impairments.texture_image, impairments.texture_crop_px, impairments.texture_m_per_px);
  }
  left_rays_ = view_rays(scene_.rig, impairments.left);
  right_rays_ = view_rays(scene_.rig, impairments.right);
  const std::uint64_t pattern_seed = splitmix64(scene_.seed ^ 0xF1ED0ull);
  fixed_pattern(scene_.rig, impairments.left, splitmix64(pattern_seed ^ 1U), left_gain_,
                left_offset_);
  fixed_pattern(scene_.rig, impairments.right, splitmix64(pattern_seed ^ 2U), right_gain_,
                right_offset_);
}

Renderer::ViewRays Renderer::view_rays(const Rig& rig, const ViewImpairment& view) {
  ViewRays rays;
  rays.focal_px = rig.focal_px * view.focal_scale;
  rays.cx = rig.cx() + view.cx_px;
  rays.cy = rig.cy() + view.cy_px;
  const double roll = view.roll_deg * std::numbers::pi / 180.0;
  rays.cos_roll = std::cos(roll);
  rays.sin_roll = std::sin(roll);
  rays.k1 = view.k1;
  rays.k2 = view.k2;
  rays.p1 = view.p1;
  rays.p2 = view.p2;
  rays.distorted = view.k1 != 0.0 || view.k2 != 0.0 || view.p1 != 0.0 || view.p2 != 0.0;
  return rays;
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

Vec3 Renderer::ray_dir(const Axes& axes, const ViewRays& view, double u, double v) {
  // The direction's optical-axis component is 1, so a hit's t is its depth.
  const double un = (u - view.cx) / view.focal_px;
  const double vn = (v - view.cy) / view.focal_px;
  // The view turned about its own optical axis (its rows then leave the rig's rows).
  double xn = view.cos_roll * un - view.sin_roll * vn;
  double yn = view.sin_roll * un + view.cos_roll * vn;
  if (view.distorted) {
    // Brown-Conrady, pixel to ray (impairments.h says why this direction).
    const double r2 = xn * xn + yn * yn;
    const double radial = 1.0 + r2 * (view.k1 + r2 * view.k2);
    const double xd = xn * radial + 2.0 * view.p1 * xn * yn + view.p2 * (r2 + 2.0 * xn * xn);
    const double yd = yn * radial + view.p1 * (r2 + 2.0 * yn * yn) + 2.0 * view.p2 * xn * yn;
    xn = xd;
    yn = yd;
  }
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
  return cast_scene(terrain_.origin(origin),
                    ray_dir(axes, right_camera ? right_rays_ : left_rays_, u, v));
}

double Renderer::sample_offset_s(int v, double fraction) const {
  const Impairments& impairments = scene_.impairments;
  const double row_s =
      scene_.rig.height > 1 ? impairments.readout_s * v / (scene_.rig.height - 1) : 0.0;
  return row_s + impairments.exposure_s * fraction;
}

double Renderer::exposure_factor(std::uint64_t frame, bool right_camera) const {
  const ExposureSteps& steps = scene_.impairments.exposure_steps;
  if (steps.every_s <= 0.0) {
    return 1.0;
  }
  const auto lag = static_cast<std::uint64_t>(right_camera ? steps.right_lag_frames : 0);
  const std::uint64_t f = frame > lag ? frame - lag : 0;
  const auto changes =
      static_cast<std::uint64_t>(static_cast<double>(f) / scene_.rig.rate_hz / steps.every_s);
  return changes % 2 == 1 ? 1.0 + steps.step : 1.0;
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
    return kTreadShade * (1.0 + kTextureGain * contrast * texture_at(hit.point.x, hit.point.z));
  }
  if (hit.surface == Surface::kBox) {
    // Each face textured over its own two axes, offset from the floor's texture.
    switch (hit.face) {
      case BoxFace::kTop:
        return kBoxTopShade *
               (1.0 + kTextureGain * contrast * texture_at(hit.point.x + 71.3, hit.point.z + 5.9));
      case BoxFace::kSideX:
        return kBoxSideShade *
               (1.0 + kTextureGain * contrast * texture_at(hit.point.z + 19.7, hit.point.y + 43.1));
      case BoxFace::kSideZ:
        return kBoxSideShade *
               (1.0 + kTextureGain * contrast * texture_at(hit.point.x + 53.5, hit.point.y + 29.3));
    }
  }
  return kRiserShade *
         (1.0 + kTextureGain * contrast * texture_at(hit.riser_u + 37.1, hit.point.y + 11.3));
}

void Renderer::render_rows(const PoseAtOffset& pose_at, int row_begin, int row_end, cv::Mat& left,
                           cv::Mat& right, cv::Mat& disparity) const {
  const Rig& rig = scene_.rig;
  const int n = scene_.render.supersample;
  const int blur = scene_.impairments.exposure_s > 0.0 ? scene_.impairments.blur_samples : 1;
  const double step = 1.0 / n;
  const double weight = 1.0 / (n * n * blur);
  const double fb = rig.focal_px * rig.baseline_m;
  const double inv_w = 1.0 / rig.width;
  const double inv_h = 1.0 / rig.height;
  // Per blur sample: the rig's axes and the two cameras' origins while this row is exposed.
  struct Sample {
    Axes axes;
    Terrain::Origin left, right;
  };
  const auto sample_at = [&](double dt_s) {
    const CameraPose pose = pose_at(dt_s);
    const Axes axes = axes_of(pose);
    const Vec3 right_position{pose.position.x + rig.baseline_m * axes.x.x,
                              pose.position.y + rig.baseline_m * axes.x.y,
                              pose.position.z + rig.baseline_m * axes.x.z};
    return Sample{axes, terrain_.origin(pose.position), terrain_.origin(right_position)};
  };
  std::vector<Sample> samples;
  samples.reserve(static_cast<std::size_t>(blur));
  for (int v = row_begin; v < row_end; ++v) {
    samples.clear();
    for (int k = 0; k < blur; ++k) {
      samples.push_back(sample_at(sample_offset_s(v, (k + 0.5) / blur)));
    }
    // The truth is the scene mid-exposure, through the left camera's pixel centre.
    const Sample centre_sample = blur == 1 ? samples.front() : sample_at(sample_offset_s(v, 0.5));
    float* out_left = left.ptr<float>(v);
    float* out_right = right.ptr<float>(v);
    float* out_disp = disparity.ptr<float>(v);
    for (int u = 0; u < rig.width; ++u) {
      double sum_left = 0.0;
      double sum_right = 0.0;
      for (const Sample& sample : samples) {
        for (int j = 0; j < n; ++j) {
          const double sv = v - 0.5 + (j + 0.5) * step;
          for (int i = 0; i < n; ++i) {
            const double su = u - 0.5 + (i + 0.5) * step;
            const double uf = (su + 0.5) * inv_w;
            const double vf = (sv + 0.5) * inv_h;
            sum_left +=
                radiance(cast_scene(sample.left, ray_dir(sample.axes, left_rays_, su, sv)), uf, vf);
            sum_right += radiance(
                cast_scene(sample.right, ray_dir(sample.axes, right_rays_, su, sv)), uf, vf);
          }
        }
      }
      out_left[u] = static_cast<float>(sum_left * weight);
      out_right[u] = static_cast<float>(sum_right * weight);
      const Hit centre =
          cast_scene(centre_sample.left, ray_dir(centre_sample.axes, left_rays_, u, v));
      out_disp[u] = centre.surface == Surface::kNone ? 0.0f : static_cast<float>(fb / centre.t);
    }
  }
}

cv::Mat Renderer::finish(const cv::Mat& radiance, const ViewImpairment& view,
                         const cv::Mat& fixed_gain, const cv::Mat& fixed_offset, double exposure,
                         std::uint64_t noise_seed) const {
  const RenderOptions& options = scene_.render;
  const SensorNoise& sensor = scene_.impairments.noise;
  cv::Mat blurred = radiance;
  // Optics blur the scene before the sensor clips it, and noise comes after the optics;
  // the sensor's gain and fixed pattern act on the light it collects, its read-out adds
  // the offsets, and the gamma curve comes last, before the 8-bit output.
  if (options.blur_sigma_px > 0.0) {
    cv::GaussianBlur(radiance, blurred, cv::Size(0, 0), options.blur_sigma_px, 0.0,
                     cv::BORDER_REFLECT);
  }
  cv::Mat grey;
  blurred.convertTo(grey, CV_32F, 255.0 * view.gain * exposure);
  if (!fixed_gain.empty()) {
    grey = grey.mul(fixed_gain);
  }
  cv::RNG rng(noise_seed);
  if (sensor.full_well_e > 0.0) {
    // Shot noise: Poisson in the electrons collected, so its variance is their number;
    // the read noise adds its own variance. A normal draw of that variance is Poisson's
    // own shape at these counts.
    const double e_per_grey = sensor.full_well_e / 255.0;
    cv::Mat variance_e =
        cv::max(grey, 0.0) * e_per_grey + sensor.read_noise_e * sensor.read_noise_e;
    cv::Mat sigma_grey;
    cv::sqrt(variance_e, sigma_grey);
    sigma_grey *= 1.0 / e_per_grey;
    cv::Mat unit(grey.size(), CV_32F);
    rng.fill(unit, cv::RNG::NORMAL, 0.0, 1.0);
    grey += unit.mul(sigma_grey);
  }
  if (options.noise_sigma > 0.0) {
    cv::Mat noise(grey.size(), CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options.noise_sigma);
    grey += noise;
  }
  if (!fixed_offset.empty()) {
    grey += fixed_offset;
  }
  if (view.black_level != 0.0) {
    grey += view.black_level;
  }
  if (view.gamma != 1.0) {
    cv::Mat unit_grey = cv::min(cv::max(grey, 0.0), 255.0) * (1.0 / 255.0);
    cv::pow(unit_grey, 1.0 / view.gamma, grey);
    grey *= 255.0;
  }
  cv::Mat out;
  grey.convertTo(out, CV_8U);  // rounds and saturates: over-exposure reads 255
  return out;
}

StereoPair Renderer::render(const CameraPose& pose, std::uint64_t frame) const {
  return render([pose](double) { return pose; }, frame);
}

StereoPair Renderer::render(const PoseAtOffset& pose_at, std::uint64_t frame) const {
  const Rig& rig = scene_.rig;
  cv::Mat left(rig.height, rig.width, CV_32F);
  cv::Mat right(rig.height, rig.width, CV_32F);
  StereoPair pair;
  pair.disparity.create(rig.height, rig.width, CV_32F);
  // Rows are independent and each is computed the same way whatever the split, so the
  // output does not depend on the number of threads.
  cv::parallel_for_(cv::Range(0, rig.height), [&](const cv::Range& range) {
    render_rows(pose_at, range.start, range.end, left, right, pair.disparity);
  });
  const std::uint64_t base = splitmix64(scene_.seed ^ splitmix64(frame));
  const Impairments& impairments = scene_.impairments;
  pair.left = finish(left, impairments.left, left_gain_, left_offset_,
                     exposure_factor(frame, false), splitmix64(base ^ 0x1EF7ull));
  pair.right = finish(right, impairments.right, right_gain_, right_offset_,
                      exposure_factor(frame, true), splitmix64(base ^ 0x5167ull));
  return pair;
}

StereoPair render_pair(const Scene& scene, const CameraPose& pose, std::uint64_t frame) {
  return Renderer(scene).render(pose, frame);
}

}  // namespace stepguard::scenegen
