#include "tools/scenegen/scene_yaml.h"

#include <charconv>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <type_traits>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "tools/scenegen/impairments_yaml.h"
#include "tools/scenegen/motion.h"
#include "tools/scenegen/presets.h"
#include "tools/scenegen/scene_reader.h"

namespace stepguard::scenegen {

namespace {

std::string number(double v) {
  return shortest_text(v);
}

Edge read_edge(const Reader& r, const YAML::Node& node, const std::string& where) {
  r.check_keys(
      node,
      {"type", "z_m", "yaw_deg", "drop_m", "riser_m", "tread_m", "steps", "direction", "profile"},
      where);
  std::string type = "curb";
  r.read(node, "type", type, where);
  Edge edge;
  if (type == "curb") {
    edge.kind = EdgeKind::kCurb;
  } else if (type == "stairs") {
    edge.kind = EdgeKind::kStairs;
  } else if (type == "profile") {
    edge.kind = EdgeKind::kProfile;
  } else {
    r.fail(node["type"], where + ".type: expected curb, stairs or profile, not '" + type + "'");
  }
  r.read(node, "z_m", edge.z_m, where);
  r.read(node, "yaw_deg", edge.yaw_deg, where);
  r.read(node, "drop_m", edge.drop_m, where);
  r.read(node, "riser_m", edge.riser_m, where);
  r.read(node, "tread_m", edge.tread_m, where);
  r.read(node, "steps", edge.steps, where);
  std::string direction = "down";
  r.read(node, "direction", direction, where);
  if (direction != "down" && direction != "up") {
    r.fail(node["direction"], where + ".direction: expected down or up, not '" + direction + "'");
  }
  edge.up = direction == "up";
  if (const YAML::Node profile = node["profile"]) {
    if (!profile.IsSequence()) {
      r.fail(profile, where + ".profile: expected a list of [s_m, dh_m]");
    }
    for (const YAML::Node& step : profile) {
      if (!step.IsSequence() || step.size() != 2) {
        r.fail(step, where + ".profile: expected [s_m, dh_m]");
      }
      try {
        edge.profile.push_back({step[0].as<double>(), step[1].as<double>()});
      } catch (const YAML::Exception&) {
        r.fail(step, where + ".profile: expected two numbers");
      }
    }
  }
  return edge;
}

// A pair [lo, hi] of numbers.
void read_span(const Reader& r, const YAML::Node& node, const char* key, double& lo, double& hi,
               const std::string& where) {
  const YAML::Node span = node[key];
  if (!span) {
    r.fail(node, where + "." + key + ": missing");
  }
  if (!span.IsSequence() || span.size() != 2) {
    r.fail(span, where + "." + key + ": expected [from, to]");
  }
  try {
    lo = span[0].as<double>();
    hi = span[1].as<double>();
  } catch (const YAML::Exception&) {
    r.fail(span, where + "." + key + ": expected two numbers");
  }
}

Box read_box(const Reader& r, const YAML::Node& node, const std::string& where) {
  r.check_keys(node, {"x_m", "z_m", "height_m"}, where);
  Box box;
  read_span(r, node, "x_m", box.x0, box.x1, where);
  read_span(r, node, "z_m", box.z0, box.z1, where);
  r.read(node, "height_m", box.height_m, where);
  return box;
}

std::vector<Region> read_regions(const Reader& r, const YAML::Node& list, bool with_factor,
                                 const std::string& where) {
  std::vector<Region> regions;
  if (!list) {
    return regions;
  }
  if (!list.IsSequence()) {
    r.fail(list, where + ": expected a list");
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node node = list[i];
    const std::string at = where + "[" + std::to_string(i) + "]";
    if (with_factor) {
      r.check_keys(node, {"space", "x", "z", "u", "v", "factor"}, at);
    } else {
      r.check_keys(node, {"space", "x", "z", "u", "v"}, at);
    }
    Region region;
    std::string space = "world";
    r.read(node, "space", space, at);
    if (space == "world") {
      region.space = RegionSpace::kWorld;
      r.read_pair(node, "x", region.x0, region.x1, at);
      r.read_pair(node, "z", region.y0, region.y1, at);
    } else if (space == "image") {
      region.space = RegionSpace::kImage;
      r.read_pair(node, "u", region.x0, region.x1, at);
      r.read_pair(node, "v", region.y0, region.y1, at);
    } else {
      r.fail(node["space"], at + ".space: expected world or image, not '" + space + "'");
    }
    r.read(node, "factor", region.factor, at);
    regions.push_back(region);
  }
  return regions;
}

Scene read_scene(const Reader& r, const YAML::Node& root) {
  r.check_keys(root,
               {"preset", "name", "description", "seed", "rig", "edges", "boxes", "walk", "motion",
                "imu", "render", "impairments", "labels", "output"},
               "the scene");
  Scene scene;
  if (const YAML::Node base = root["preset"]) {
    try {
      scene = preset(base.as<std::string>());
    } catch (const std::exception& e) {
      r.fail(base, e.what());
    }
  }
  r.read(root, "name", scene.name, "scene");
  r.read(root, "description", scene.description, "scene");
  r.read(root, "seed", scene.seed, "scene");

  if (const YAML::Node rig = root["rig"]) {
    r.check_keys(
        rig,
        {"width", "height", "focal_px", "baseline_m", "camera_height_m", "tilt_deg", "rate_hz"},
        "rig");
    r.read(rig, "width", scene.rig.width, "rig");
    r.read(rig, "height", scene.rig.height, "rig");
    r.read(rig, "focal_px", scene.rig.focal_px, "rig");
    r.read(rig, "baseline_m", scene.rig.baseline_m, "rig");
    r.read(rig, "camera_height_m", scene.rig.camera_height_m, "rig");
    r.read(rig, "tilt_deg", scene.rig.tilt_deg, "rig");
    r.read(rig, "rate_hz", scene.rig.rate_hz, "rig");
  }
  if (const YAML::Node edges = root["edges"]) {
    if (!edges.IsSequence()) {
      r.fail(edges, "edges: expected a list");
    }
    scene.edges.clear();
    for (std::size_t i = 0; i < edges.size(); ++i) {
      scene.edges.push_back(read_edge(r, edges[i], "edges[" + std::to_string(i) + "]"));
    }
  }
  if (const YAML::Node boxes = root["boxes"]) {
    if (!boxes.IsSequence()) {
      r.fail(boxes, "boxes: expected a list");
    }
    scene.boxes.clear();
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      scene.boxes.push_back(read_box(r, boxes[i], "boxes[" + std::to_string(i) + "]"));
    }
  }
  if (const YAML::Node walk = root["walk"]) {
    r.check_keys(walk, {"start_z_m", "x_m", "speed_mps", "duration_s", "stop_at_z_m", "stand_s"},
                 "walk");
    r.read(walk, "start_z_m", scene.walk.start_z_m, "walk");
    r.read(walk, "x_m", scene.walk.x_m, "walk");
    r.read(walk, "speed_mps", scene.walk.speed_mps, "walk");
    r.read(walk, "duration_s", scene.walk.duration_s, "walk");
    if (const YAML::Node stop = walk["stop_at_z_m"]) {
      if (stop.IsNull()) {
        scene.walk.stop_at_z_m.reset();
      } else {
        double z = 0.0;
        r.read(walk, "stop_at_z_m", z, "walk");
        scene.walk.stop_at_z_m = z;
      }
    }
    r.read(walk, "stand_s", scene.walk.stand_s, "walk");
  }
  if (const YAML::Node motion = root["motion"]) {
    r.check_keys(motion,
                 {"stride_hz", "pitch_amplitude_deg", "roll_amplitude_deg", "bob_amplitude_m",
                  "bump_every_s", "bump_pitch_deg", "bump_s", "trace_csv"},
                 "motion");
    Motion& m = scene.motion;
    r.read(motion, "stride_hz", m.stride_hz, "motion");
    r.read(motion, "pitch_amplitude_deg", m.pitch_amplitude_deg, "motion");
    r.read(motion, "roll_amplitude_deg", m.roll_amplitude_deg, "motion");
    r.read(motion, "bob_amplitude_m", m.bob_amplitude_m, "motion");
    r.read(motion, "bump_every_s", m.bump_every_s, "motion");
    r.read(motion, "bump_pitch_deg", m.bump_pitch_deg, "motion");
    r.read(motion, "bump_s", m.bump_s, "motion");
    r.read(motion, "trace_csv", m.trace_csv, "motion");
    if (!m.trace_csv.empty()) {
      // A relative path is the scene file's neighbour.
      std::filesystem::path trace(m.trace_csv);
      if (trace.is_relative() && !r.base_dir().empty()) {
        trace = std::filesystem::path(r.base_dir()) / trace;
      }
      m.trace_csv = trace.string();
      try {
        m.trace = read_motion_trace(m.trace_csv);
      } catch (const SceneError& e) {
        r.fail(motion["trace_csv"], e.what());
      }
    }
  }
  if (const YAML::Node render = root["render"]) {
    r.check_keys(render,
                 {"supersample", "noise_sigma", "blur_sigma_px", "texture_contrast", "low_texture",
                  "overexposed"},
                 "render");
    r.read(render, "supersample", scene.render.supersample, "render");
    r.read(render, "noise_sigma", scene.render.noise_sigma, "render");
    r.read(render, "blur_sigma_px", scene.render.blur_sigma_px, "render");
    r.read(render, "texture_contrast", scene.render.texture_contrast, "render");
    if (render["low_texture"]) {
      scene.render.low_texture = read_regions(r, render["low_texture"], true, "render.low_texture");
    }
    if (render["overexposed"]) {
      scene.render.overexposed =
          read_regions(r, render["overexposed"], false, "render.overexposed");
    }
  }
  if (const YAML::Node impairments = root["impairments"]) {
    read_impairments(r, impairments, scene.impairments);
  }
  if (const YAML::Node imu = root["imu"]) {
    r.check_keys(imu, {"rate_hz", "gyro_bias_dps", "gyro_noise_dps", "accel_noise_m_s2"}, "imu");
    r.read(imu, "rate_hz", scene.imu.rate_hz, "imu");
    if (const YAML::Node bias = imu["gyro_bias_dps"]) {
      if (!bias.IsSequence() || bias.size() != 3) {
        r.fail(bias, "imu.gyro_bias_dps: expected [x, y, z]");
      }
      for (std::size_t i = 0; i < 3; ++i) {
        try {
          scene.imu.gyro_bias_dps[i] = bias[i].as<double>();
        } catch (const YAML::Exception&) {
          r.fail(bias[i], "imu.gyro_bias_dps: expected three numbers");
        }
      }
    }
    r.read(imu, "gyro_noise_dps", scene.imu.gyro_noise_dps, "imu");
    r.read(imu, "accel_noise_m_s2", scene.imu.accel_noise_m_s2, "imu");
  }
  if (const YAML::Node labels = root["labels"]) {
    r.check_keys(labels, {"danger_m", "warning_m", "half_width_m"}, "labels");
    r.read(labels, "danger_m", scene.bands.danger_m, "labels");
    r.read(labels, "warning_m", scene.bands.warning_m, "labels");
    r.read(labels, "half_width_m", scene.bands.half_width_m, "labels");
  }
  if (const YAML::Node output = root["output"]) {
    r.check_keys(output,
                 {"right_offset_ns", "omit_right_frames", "ground_truth", "max_frames", "tum_rgbd",
                  "pgm_views"},
                 "output");
    r.read(output, "right_offset_ns", scene.output.right_offset_ns, "output");
    r.read(output, "omit_right_frames", scene.output.omit_right_frames, "output");
    r.read(output, "ground_truth", scene.output.ground_truth, "output");
    r.read(output, "max_frames", scene.output.max_frames, "output");
    r.read(output, "tum_rgbd", scene.output.tum_rgbd, "output");
    r.read(output, "pgm_views", scene.output.pgm_views, "output");
  }
  return scene;
}

void emit_regions(YAML::Emitter& e, const std::vector<Region>& regions, bool with_factor) {
  if (regions.empty()) {
    e << YAML::Flow;  // "[]" on the key's line
  }
  e << YAML::BeginSeq;
  for (const Region& region : regions) {
    const bool world = region.space == RegionSpace::kWorld;
    e << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "space" << YAML::Value << (world ? "world" : "image");
    e << YAML::Key << (world ? "x" : "u") << YAML::Value << YAML::Flow << YAML::BeginSeq
      << number(region.x0) << number(region.x1) << YAML::EndSeq;
    e << YAML::Key << (world ? "z" : "v") << YAML::Value << YAML::Flow << YAML::BeginSeq
      << number(region.y0) << number(region.y1) << YAML::EndSeq;
    if (with_factor) {
      e << YAML::Key << "factor" << YAML::Value << number(region.factor);
    }
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
}

}  // namespace

namespace {

Scene parse_scene(const std::string& text, const std::string& source, const std::string& base_dir) {
  const Reader reader(source, base_dir);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw SceneError(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                     std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!root || root.IsNull()) {
    throw SceneError(source + ": the scene file is empty");
  }
  Scene scene = read_scene(reader, root);
  try {
    validate(scene);
  } catch (const SceneError& e) {
    throw SceneError(source + ": " + e.what());
  }
  return scene;
}

}  // namespace

Scene parse_scene_yaml(const std::string& text, const std::string& source) {
  return parse_scene(text, source, std::filesystem::path(source).parent_path().string());
}

Scene apply_setting(const Scene& scene, const std::string& setting) {
  const std::size_t equals = setting.find('=');
  if (equals == std::string::npos || equals == 0) {
    throw SceneError("--set " + setting + ": expected KEY=VALUE, e.g. impairments.right.cy_px=1");
  }
  const std::string key = setting.substr(0, equals);
  YAML::Node value;
  try {
    value = YAML::Load(setting.substr(equals + 1));
  } catch (const YAML::Exception& e) {
    throw SceneError("--set " + setting + ": the value is no YAML: " + e.msg);
  }
  YAML::Node root = YAML::Load(scene_to_yaml(scene));
  YAML::Node node = root;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t dot = key.find('.', begin);
    const std::string part = key.substr(begin, dot == std::string::npos ? dot : dot - begin);
    if (part.empty()) {
      throw SceneError("--set " + setting + ": an empty part in the key");
    }
    if (!node.IsMap() && node.IsDefined() && !node.IsNull()) {
      throw SceneError("--set " + setting + ": " + key.substr(0, begin - 1) + " is no section");
    }
    if (dot == std::string::npos) {
      node[part] = value;
      break;
    }
    // reset() rebinds the handle; plain assignment would overwrite the node it names.
    YAML::Node child = node[part];
    node.reset(child);
    begin = dot + 1;
  }
  // The paths in the setting are the working directory's, as on any command line.
  return parse_scene(YAML::Dump(root), "--set " + setting, "");
}

Scene load_scene_yaml(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw SceneError(path + ": cannot open the scene file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene_yaml(text.str(), path);
}

std::string scene_to_yaml(const Scene& scene) {
  YAML::Emitter e;
  e << YAML::Comment("stepguard-scenegen scene: stepguard-scenegen --scene THIS --out DIR");
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << scene.name;
  e << YAML::Key << "description" << YAML::Value << scene.description;
  e << YAML::Key << "seed" << YAML::Value << scene.seed;

  const Rig& rig = scene.rig;
  e << YAML::Key << "rig" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "width" << YAML::Value << rig.width;
  e << YAML::Key << "height" << YAML::Value << rig.height;
  e << YAML::Key << "focal_px" << YAML::Value << number(rig.focal_px);
  e << YAML::Key << "baseline_m" << YAML::Value << number(rig.baseline_m);
  e << YAML::Key << "camera_height_m" << YAML::Value << number(rig.camera_height_m);
  e << YAML::Key << "tilt_deg" << YAML::Value << number(rig.tilt_deg);
  e << YAML::Key << "rate_hz" << YAML::Value << number(rig.rate_hz);
  e << YAML::EndMap;

  e << YAML::Key << "edges" << YAML::Value;
  if (scene.edges.empty()) {
    e << YAML::Flow;
  }
  e << YAML::BeginSeq;
  for (const Edge& edge : scene.edges) {
    e << YAML::Flow << YAML::BeginMap;
    if (edge.kind == EdgeKind::kCurb) {
      e << YAML::Key << "type" << YAML::Value << "curb";
      e << YAML::Key << "z_m" << YAML::Value << number(edge.z_m);
      e << YAML::Key << "drop_m" << YAML::Value << number(edge.drop_m);
    } else if (edge.kind == EdgeKind::kStairs) {
      e << YAML::Key << "type" << YAML::Value << "stairs";
      e << YAML::Key << "z_m" << YAML::Value << number(edge.z_m);
      e << YAML::Key << "riser_m" << YAML::Value << number(edge.riser_m);
      e << YAML::Key << "tread_m" << YAML::Value << number(edge.tread_m);
      e << YAML::Key << "steps" << YAML::Value << edge.steps;
      e << YAML::Key << "direction" << YAML::Value << (edge.up ? "up" : "down");
    } else {
      e << YAML::Key << "type" << YAML::Value << "profile";
      e << YAML::Key << "z_m" << YAML::Value << number(edge.z_m);
      e << YAML::Key << "profile" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (const ProfileStep& step : edge.profile) {
        e << YAML::Flow << YAML::BeginSeq << number(step.s_m) << number(step.dh_m) << YAML::EndSeq;
      }
      e << YAML::EndSeq;
    }
    e << YAML::Key << "yaw_deg" << YAML::Value << number(edge.yaw_deg);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;

  if (!scene.boxes.empty()) {
    e << YAML::Key << "boxes" << YAML::Value << YAML::BeginSeq;
    for (const Box& box : scene.boxes) {
      e << YAML::Flow << YAML::BeginMap;
      e << YAML::Key << "x_m" << YAML::Value << YAML::Flow << YAML::BeginSeq << number(box.x0)
        << number(box.x1) << YAML::EndSeq;
      e << YAML::Key << "z_m" << YAML::Value << YAML::Flow << YAML::BeginSeq << number(box.z0)
        << number(box.z1) << YAML::EndSeq;
      e << YAML::Key << "height_m" << YAML::Value << number(box.height_m);
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
  }

  const Walk& walk = scene.walk;
  e << YAML::Key << "walk" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "start_z_m" << YAML::Value << number(walk.start_z_m);
  e << YAML::Key << "x_m" << YAML::Value << number(walk.x_m);
  e << YAML::Key << "speed_mps" << YAML::Value << number(walk.speed_mps);
  e << YAML::Key << "duration_s" << YAML::Value << number(walk.duration_s);
  e << YAML::Key << "stop_at_z_m" << YAML::Value;
  if (walk.stop_at_z_m) {
    e << number(*walk.stop_at_z_m);
  } else {
    e << YAML::Null;
  }
  e << YAML::Key << "stand_s" << YAML::Value << number(walk.stand_s);
  e << YAML::EndMap;

  const Motion& motion = scene.motion;
  e << YAML::Key << "motion" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "stride_hz" << YAML::Value << number(motion.stride_hz);
  e << YAML::Key << "pitch_amplitude_deg" << YAML::Value << number(motion.pitch_amplitude_deg);
  e << YAML::Key << "roll_amplitude_deg" << YAML::Value << number(motion.roll_amplitude_deg);
  e << YAML::Key << "bob_amplitude_m" << YAML::Value << number(motion.bob_amplitude_m);
  e << YAML::Key << "bump_every_s" << YAML::Value << number(motion.bump_every_s);
  e << YAML::Key << "bump_pitch_deg" << YAML::Value << number(motion.bump_pitch_deg);
  e << YAML::Key << "bump_s" << YAML::Value << number(motion.bump_s);
  e << YAML::Key << "trace_csv" << YAML::Value << motion.trace_csv;
  e << YAML::EndMap;

  const ImuModel& imu = scene.imu;
  e << YAML::Key << "imu" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "rate_hz" << YAML::Value << number(imu.rate_hz);
  e << YAML::Key << "gyro_bias_dps" << YAML::Value << YAML::Flow << YAML::BeginSeq
    << number(imu.gyro_bias_dps[0]) << number(imu.gyro_bias_dps[1]) << number(imu.gyro_bias_dps[2])
    << YAML::EndSeq;
  e << YAML::Key << "gyro_noise_dps" << YAML::Value << number(imu.gyro_noise_dps);
  e << YAML::Key << "accel_noise_m_s2" << YAML::Value << number(imu.accel_noise_m_s2);
  e << YAML::EndMap;

  const RenderOptions& render = scene.render;
  e << YAML::Key << "render" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "supersample" << YAML::Value << render.supersample;
  e << YAML::Key << "noise_sigma" << YAML::Value << number(render.noise_sigma);
  e << YAML::Key << "blur_sigma_px" << YAML::Value << number(render.blur_sigma_px);
  e << YAML::Key << "texture_contrast" << YAML::Value << number(render.texture_contrast);
  e << YAML::Key << "low_texture" << YAML::Value;
  emit_regions(e, render.low_texture, true);
  e << YAML::Key << "overexposed" << YAML::Value;
  emit_regions(e, render.overexposed, false);
  e << YAML::EndMap;
  emit_impairments(e, scene.impairments);

  e << YAML::Key << "labels" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "danger_m" << YAML::Value << number(scene.bands.danger_m);
  e << YAML::Key << "warning_m" << YAML::Value << number(scene.bands.warning_m);
  e << YAML::Key << "half_width_m" << YAML::Value << number(scene.bands.half_width_m);
  e << YAML::EndMap;

  const OutputOptions& output = scene.output;
  e << YAML::Key << "output" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "right_offset_ns" << YAML::Value << output.right_offset_ns;
  e << YAML::Key << "omit_right_frames" << YAML::Value << YAML::Flow << output.omit_right_frames;
  e << YAML::Key << "ground_truth" << YAML::Value << output.ground_truth;
  e << YAML::Key << "max_frames" << YAML::Value << output.max_frames;
  e << YAML::Key << "tum_rgbd" << YAML::Value << output.tum_rgbd;
  e << YAML::Key << "pgm_views" << YAML::Value << output.pgm_views;
  e << YAML::EndMap;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace stepguard::scenegen
