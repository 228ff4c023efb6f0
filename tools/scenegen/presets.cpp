#include "tools/scenegen/presets.h"

#include <string_view>

namespace stepguard::scenegen {

namespace {

Scene base(const std::string& name, const std::string& description) {
  Scene scene;
  scene.name = name;
  scene.description = description;
  return scene;
}

// Approach a curb at 4.5 m, stop 0.5 m before it (danger) for 2 s, then step down and
// walk on (safe once it is behind).
Scene curb_walk(const std::string& name, double drop_m, double yaw_deg) {
  Scene scene = base(name, "approach a " + std::to_string(static_cast<int>(drop_m * 100 + 0.5)) +
                               " cm curb" + (yaw_deg != 0.0 ? " at an angle" : "") +
                               ", stop before it, then step down and walk on");
  scene.edges = {curb(4.5, drop_m, yaw_deg)};
  scene.walk.start_z_m = 0.0;
  scene.walk.speed_mps = 1.0;
  scene.walk.stop_at_z_m = 4.0;
  scene.walk.stand_s = 2.0;
  scene.walk.duration_s = 10.0;
  return scene;
}

// Approach the top of a staircase at 5 m and stand 0.4 m before its first edge.
Scene stairs_walk(const std::string& name, const std::string& description) {
  Scene scene = base(name, description);
  scene.edges = {stairs(5.0, 0.17, 0.28, 8)};
  scene.walk.start_z_m = 0.0;
  scene.walk.speed_mps = 1.0;
  scene.walk.stop_at_z_m = 4.6;
  scene.walk.stand_s = 10.0;
  scene.walk.duration_s = 9.0;
  return scene;
}

// The "-walking" variants: a body-worn rig's motion (robotic-sensing section 2): tilt +-5
// degrees at the step frequency, roll +-2 degrees at the stride's (0.9 Hz), 1.5 cm of bob,
// and a 2 degree jolt every 1.7 s; with a 200 Hz IMU measuring it.
constexpr std::string_view kWalkingSuffix = "-walking";

void add_walking_motion(Scene& scene) {
  scene.name += kWalkingSuffix;
  scene.description +=
      "; carried with walking motion: tilt +-5 deg at 1.8 Hz, roll +-2 deg, "
      "bob 1.5 cm, a 2 deg bump every 1.7 s";
  scene.motion.stride_hz = 0.9;
  scene.motion.pitch_amplitude_deg = 5.0;
  scene.motion.roll_amplitude_deg = 2.0;
  scene.motion.bob_amplitude_m = 0.015;
  scene.motion.bump_every_s = 1.7;
  scene.motion.bump_pitch_deg = 2.0;
  scene.motion.bump_s = 0.2;
  scene.imu.rate_hz = 200.0;  // a body-worn rig's gyroscope, for the ground tracker
}

}  // namespace

std::vector<std::string> preset_names() {
  return {"demo-walk",        "flat-floor",         "curb-4cm",          "curb-12cm",
          "curb-18cm",        "angled-curb-30deg",  "stairs-down",       "low-texture-stairs",
          "noisy-stairs",     "flat-floor-walking", "curb-12cm-walking", "stairs-down-walking",
          "demo-walk-walking"};
}

Scene preset(const std::string& name) {
  if (name.size() > kWalkingSuffix.size() && name.ends_with(kWalkingSuffix)) {
    Scene scene = preset(name.substr(0, name.size() - kWalkingSuffix.size()));
    add_walking_motion(scene);
    return scene;
  }
  if (name == "demo-walk") {
    // 25 s along a corridor: safe, a 12 cm curb at 6 m (warning, danger, safe once
    // crossed), then a staircase at 18 m approached to 0.4 m and stood at for 3 s.
    Scene scene = base(name,
                       "corridor walk: 12 cm curb down at 6 m, descending staircase (8 x 17 cm) "
                       "at 18 m, stop 0.4 m before it for 3 s");
    scene.edges = {curb(6.0, 0.12), stairs(18.0, 0.17, 0.28, 8)};
    scene.walk.start_z_m = -4.0;
    scene.walk.speed_mps = 1.0;
    scene.walk.stop_at_z_m = 17.6;
    scene.walk.stand_s = 3.0;
    scene.walk.duration_s = 24.6;
    return scene;
  }
  if (name == "flat-floor") {
    Scene scene = base(name, "10 s of walking on a flat floor: safe throughout");
    scene.walk.duration_s = 10.0;
    return scene;
  }
  if (name == "curb-4cm") {
    return curb_walk(name, 0.04, 0.0);
  }
  if (name == "curb-12cm") {
    return curb_walk(name, 0.12, 0.0);
  }
  if (name == "curb-18cm") {
    return curb_walk(name, 0.18, 0.0);
  }
  if (name == "angled-curb-30deg") {
    return curb_walk(name, 0.12, 30.0);
  }
  if (name == "stairs-down") {
    return stairs_walk(name,
                       "approach a descending staircase (8 x 17 cm, 28 cm treads) at 5 m "
                       "and stop 0.4 m before it");
  }
  if (name == "low-texture-stairs") {
    // Mild sensor noise: without any, even a faint texture matches perfectly.
    Scene scene = stairs_walk(name,
                              "stairs-down with a low-texture strip of floor (contrast 0.05) on "
                              "the left before the edge, and pixel noise sigma 2");
    scene.render.low_texture.push_back({RegionSpace::kWorld, -1.0, -0.05, 2.5, 5.0, 0.05});
    scene.render.noise_sigma = 2.0;
    return scene;
  }
  if (name == "noisy-stairs") {
    Scene scene = stairs_walk(name, "stairs-down with pixel noise (sigma 4) and slight blur");
    scene.render.noise_sigma = 4.0;
    scene.render.blur_sigma_px = 0.7;
    return scene;
  }
  std::string known;
  for (const std::string& n : preset_names()) {
    known += (known.empty() ? "" : ", ") + n;
  }
  throw SceneError("unknown preset '" + name + "' (known: " + known + ")");
}

}  // namespace stepguard::scenegen
