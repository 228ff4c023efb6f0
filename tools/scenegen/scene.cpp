#include "tools/scenegen/scene.h"

#include "tools/scenegen/terrain.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace stepguard::scenegen {

namespace {

// Caps the work per ray (the caster keeps its events on the stack).
constexpr std::size_t kMaxProfileSteps = 256;

void require(bool ok, const std::string& what) {
  if (!ok) {
    throw SceneError(what);
  }
}

bool finite(double v) {
  return std::isfinite(v);
}

void validate_region(const Region& region, const std::string& where) {
  require(finite(region.x0) && finite(region.x1) && finite(region.y0) && finite(region.y1),
          where + ": coordinates must be finite");
  require(region.x0 <= region.x1 && region.y0 <= region.y1,
          where + ": the rectangle's minimum must not exceed its maximum");
  require(region.factor >= 0.0 && region.factor <= 1.0, where + ".factor must be within 0..1");
}

}  // namespace

Edge curb(double z_m, double drop_m, double yaw_deg) {
  Edge edge;
  edge.kind = EdgeKind::kCurb;
  edge.z_m = z_m;
  edge.drop_m = drop_m;
  edge.yaw_deg = yaw_deg;
  return edge;
}

Edge stairs(double z_m, double riser_m, double tread_m, int steps, double yaw_deg) {
  Edge edge;
  edge.kind = EdgeKind::kStairs;
  edge.z_m = z_m;
  edge.riser_m = riser_m;
  edge.tread_m = tread_m;
  edge.steps = steps;
  edge.yaw_deg = yaw_deg;
  return edge;
}

Edge stairs_up(double z_m, double riser_m, double tread_m, int steps, double yaw_deg) {
  Edge edge = stairs(z_m, riser_m, tread_m, steps, yaw_deg);
  edge.up = true;
  return edge;
}

std::vector<ProfileStep> edge_profile(const Edge& edge) {
  std::vector<ProfileStep> steps;
  switch (edge.kind) {
    case EdgeKind::kCurb:
      steps.push_back({0.0, -edge.drop_m});
      break;
    case EdgeKind::kStairs:
      for (int i = 0; i < edge.steps; ++i) {
        steps.push_back({i * edge.tread_m, edge.up ? edge.riser_m : -edge.riser_m});
      }
      break;
    case EdgeKind::kProfile:
      steps = edge.profile;
      break;
  }
  std::stable_sort(steps.begin(), steps.end(),
                   [](const ProfileStep& a, const ProfileStep& b) { return a.s_m < b.s_m; });
  return steps;
}

void set_resolution(Scene& scene, int width, int height) {
  require(width > 0 && height > 0, "resolution must be positive");
  const double scale = static_cast<double>(height) / scene.rig.height;
  scene.rig.focal_px *= scale;
  scale_pixels(scene.impairments, scale);
  scene.rig.width = width;
  scene.rig.height = height;
}

void validate(const Scene& scene) {
  const Rig& rig = scene.rig;
  require(rig.width >= 16 && rig.width <= 8192, "rig.width must be within 16..8192");
  require(rig.height >= 16 && rig.height <= 8192, "rig.height must be within 16..8192");
  require(finite(rig.focal_px) && rig.focal_px > 0.0, "rig.focal_px must be positive");
  require(finite(rig.baseline_m) && rig.baseline_m > 0.0, "rig.baseline_m must be positive");
  require(finite(rig.camera_height_m) && rig.camera_height_m > 0.0,
          "rig.camera_height_m must be positive");
  require(finite(rig.tilt_deg) && rig.tilt_deg > -89.0 && rig.tilt_deg < 89.0,
          "rig.tilt_deg must be within -89..89");
  require(finite(rig.rate_hz) && rig.rate_hz > 0.0 && rig.rate_hz <= 1000.0,
          "rig.rate_hz must be within 0..1000");
  const ImuModel& imu = scene.imu;
  require(finite(imu.rate_hz) && imu.rate_hz >= 0.0 && imu.rate_hz <= 4000.0,
          "imu.rate_hz must be within 0..4000 (0: no IMU)");
  require(finite(imu.gyro_noise_dps) && imu.gyro_noise_dps >= 0.0 && finite(imu.accel_noise_m_s2) &&
              imu.accel_noise_m_s2 >= 0.0,
          "imu.gyro_noise_dps and imu.accel_noise_m_s2 must not be negative");
  for (const double bias : imu.gyro_bias_dps) {
    require(finite(bias) && std::abs(bias) <= 100.0, "imu.gyro_bias_dps must be within +-100");
  }

  require(scene.edges.size() <= Terrain::kMaxEdges,
          "the terrain has more than " + std::to_string(Terrain::kMaxEdges) + " edges");
  std::size_t total_steps = 0;
  for (std::size_t i = 0; i < scene.edges.size(); ++i) {
    const Edge& edge = scene.edges[i];
    const std::string where = "edges[" + std::to_string(i) + "]";
    require(finite(edge.z_m), where + ".z_m must be finite");
    require(finite(edge.yaw_deg) && std::abs(edge.yaw_deg) <= 80.0,
            where + ".yaw_deg must be within -80..80");
    if (edge.kind == EdgeKind::kCurb) {
      require(finite(edge.drop_m) && edge.drop_m != 0.0, where + ".drop_m must be non-zero");
    } else if (edge.kind == EdgeKind::kStairs) {
      require(edge.steps >= 1, where + ".steps must be at least 1");
      require(finite(edge.riser_m) && edge.riser_m > 0.0, where + ".riser_m must be positive");
      require(finite(edge.tread_m) && edge.tread_m > 0.0, where + ".tread_m must be positive");
    } else {
      require(!edge.profile.empty(), where + ".profile must not be empty");
      for (const ProfileStep& step : edge.profile) {
        require(finite(step.s_m) && finite(step.dh_m), where + ".profile values must be finite");
      }
    }
    total_steps += edge_profile(edge).size();
  }
  require(
      total_steps <= kMaxProfileSteps,
      "the terrain has more than " + std::to_string(kMaxProfileSteps) + " profile steps in all");

  for (std::size_t i = 0; i < scene.boxes.size(); ++i) {
    const Box& box = scene.boxes[i];
    const std::string where = "boxes[" + std::to_string(i) + "]";
    require(finite(box.x0) && finite(box.x1) && box.x1 > box.x0, where + ".x_m must rise");
    require(finite(box.z0) && finite(box.z1) && box.z1 > box.z0, where + ".z_m must rise");
    require(finite(box.height_m) && box.height_m > 0.0, where + ".height_m must be positive");
  }

  const Walk& walk = scene.walk;
  require(finite(walk.start_z_m) && finite(walk.x_m), "walk.start_z_m and walk.x_m must be finite");
  require(finite(walk.speed_mps) && walk.speed_mps >= 0.0, "walk.speed_mps must not be negative");
  require(finite(walk.duration_s) && walk.duration_s > 0.0 && walk.duration_s <= 36000.0,
          "walk.duration_s must be within 0..36000");
  require(!walk.stop_at_z_m || finite(*walk.stop_at_z_m), "walk.stop_at_z_m must be finite");
  require(finite(walk.stand_s) && walk.stand_s >= 0.0, "walk.stand_s must not be negative");
  const Motion& motion = scene.motion;
  require(finite(motion.stride_hz) && motion.stride_hz > 0.0 && motion.stride_hz <= 5.0,
          "motion.stride_hz must be within 0..5");
  require(finite(motion.pitch_amplitude_deg) && std::abs(motion.pitch_amplitude_deg) <= 20.0,
          "motion.pitch_amplitude_deg must be within -20..20");
  require(finite(motion.roll_amplitude_deg) && std::abs(motion.roll_amplitude_deg) <= 20.0,
          "motion.roll_amplitude_deg must be within -20..20");
  require(finite(motion.bob_amplitude_m) && std::abs(motion.bob_amplitude_m) <= 0.2,
          "motion.bob_amplitude_m must be within -0.2..0.2");
  require(finite(motion.bump_every_s) && motion.bump_every_s >= 0.0,
          "motion.bump_every_s must not be negative");
  require(finite(motion.bump_pitch_deg) && std::abs(motion.bump_pitch_deg) <= 20.0,
          "motion.bump_pitch_deg must be within -20..20");
  require(finite(motion.bump_s) && motion.bump_s > 0.0 &&
              (motion.bump_every_s == 0.0 || motion.bump_s < motion.bump_every_s),
          "motion.bump_s must be positive and shorter than motion.bump_every_s");

  const RenderOptions& render = scene.render;
  require(render.supersample >= 1 && render.supersample <= 8,
          "render.supersample must be within 1..8");
  require(finite(render.noise_sigma) && render.noise_sigma >= 0.0,
          "render.noise_sigma must not be negative");
  require(
      finite(render.blur_sigma_px) && render.blur_sigma_px >= 0.0 && render.blur_sigma_px <= 20.0,
      "render.blur_sigma_px must be within 0..20");
  require(finite(render.texture_contrast) && render.texture_contrast >= 0.0,
          "render.texture_contrast must not be negative");
  for (std::size_t i = 0; i < render.low_texture.size(); ++i) {
    validate_region(render.low_texture[i], "render.low_texture[" + std::to_string(i) + "]");
  }
  for (std::size_t i = 0; i < render.overexposed.size(); ++i) {
    validate_region(render.overexposed[i], "render.overexposed[" + std::to_string(i) + "]");
  }

  validate(scene.impairments);

  const LabelBands& bands = scene.bands;
  require(finite(bands.danger_m) && bands.danger_m > 0.0, "labels.danger_m must be positive");
  require(finite(bands.warning_m) && bands.warning_m > bands.danger_m,
          "labels.warning_m must exceed labels.danger_m");
  require(finite(bands.half_width_m) && bands.half_width_m >= 0.0,
          "labels.half_width_m must not be negative");

  require(scene.output.max_frames >= 0, "output.max_frames must not be negative");
  for (int index : scene.output.omit_right_frames) {
    require(index >= 0, "output.omit_right_frames must hold frame indices (>= 0)");
  }
}

}  // namespace stepguard::scenegen
