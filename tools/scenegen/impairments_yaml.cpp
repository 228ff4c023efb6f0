#include "tools/scenegen/impairments_yaml.h"

#include <filesystem>
#include <system_error>

namespace stepguard::scenegen {

namespace {

// The number fields, named once for both reading and writing.
struct ViewField {
  const char* key;
  double ViewImpairment::*member;
};
constexpr ViewField kViewFields[] = {
    {"k1", &ViewImpairment::k1},
    {"k2", &ViewImpairment::k2},
    {"p1", &ViewImpairment::p1},
    {"p2", &ViewImpairment::p2},
    {"focal_scale", &ViewImpairment::focal_scale},
    {"cx_px", &ViewImpairment::cx_px},
    {"cy_px", &ViewImpairment::cy_px},
    {"roll_deg", &ViewImpairment::roll_deg},
    {"gain", &ViewImpairment::gain},
    {"gamma", &ViewImpairment::gamma},
    {"black_level", &ViewImpairment::black_level},
    {"vignetting", &ViewImpairment::vignetting},
    {"prnu", &ViewImpairment::prnu},
    {"dsnu_grey", &ViewImpairment::dsnu_grey},
};

struct Field {
  const char* key;
  double Impairments::*member;
};
constexpr Field kFields[] = {
    {"exposure_s", &Impairments::exposure_s},
    {"readout_s", &Impairments::readout_s},
    {"texture_m_per_px", &Impairments::texture_m_per_px},
};

void read_view(const Reader& r, const YAML::Node& node, ViewImpairment& view,
               const std::string& where) {
  r.expect_map(node, where);
  for (const auto& item : node) {
    const std::string key = item.first.Scalar();
    bool known = false;
    for (const ViewField& field : kViewFields) {
      if (key == field.key) {
        r.read(node, field.key, view.*field.member, where);
        known = true;
      }
    }
    if (!known) {
      r.fail(item.first, "unknown key '" + key + "' in " + where);
    }
  }
}

bool same_view(const ViewImpairment& a, const ViewImpairment& b) {
  for (const ViewField& field : kViewFields) {
    if (a.*field.member != b.*field.member) {
      return false;
    }
  }
  return true;
}

bool is_ideal(const Impairments& x) {
  const Impairments ideal;
  for (const Field& field : kFields) {
    if (x.*field.member != ideal.*field.member) {
      return false;
    }
  }
  return same_view(x.left, ideal.left) && same_view(x.right, ideal.right) &&
         x.noise.full_well_e == ideal.noise.full_well_e &&
         x.noise.read_noise_e == ideal.noise.read_noise_e &&
         x.exposure_steps.every_s == ideal.exposure_steps.every_s &&
         x.exposure_steps.step == ideal.exposure_steps.step &&
         x.exposure_steps.right_lag_frames == ideal.exposure_steps.right_lag_frames &&
         x.blur_samples == ideal.blur_samples && x.texture_image == ideal.texture_image &&
         x.texture_crop_px == ideal.texture_crop_px;
}

void emit_view(YAML::Emitter& e, const char* key, const ViewImpairment& view) {
  const ViewImpairment ideal;
  if (same_view(view, ideal)) {
    return;
  }
  e << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap;
  for (const ViewField& field : kViewFields) {
    if (view.*field.member != ideal.*field.member) {
      e << YAML::Key << field.key << YAML::Value << shortest_text(view.*field.member);
    }
  }
  e << YAML::EndMap;
}

}  // namespace

void read_impairments(const Reader& r, const YAML::Node& node, Impairments& out) {
  const std::string where = "impairments";
  r.check_keys(node,
               {"left", "right", "noise", "exposure_steps", "exposure_s", "blur_samples",
                "readout_s", "texture_image", "texture_crop_px", "texture_m_per_px"},
               where);
  if (const YAML::Node left = node["left"]) {
    read_view(r, left, out.left, where + ".left");
  }
  if (const YAML::Node right = node["right"]) {
    read_view(r, right, out.right, where + ".right");
  }
  if (const YAML::Node noise = node["noise"]) {
    r.check_keys(noise, {"full_well_e", "read_noise_e"}, where + ".noise");
    r.read(noise, "full_well_e", out.noise.full_well_e, where + ".noise");
    r.read(noise, "read_noise_e", out.noise.read_noise_e, where + ".noise");
  }
  if (const YAML::Node steps = node["exposure_steps"]) {
    const std::string at = where + ".exposure_steps";
    r.check_keys(steps, {"every_s", "step", "right_lag_frames"}, at);
    r.read(steps, "every_s", out.exposure_steps.every_s, at);
    r.read(steps, "step", out.exposure_steps.step, at);
    r.read(steps, "right_lag_frames", out.exposure_steps.right_lag_frames, at);
  }
  for (const Field& field : kFields) {
    r.read(node, field.key, out.*field.member, where);
  }
  r.read(node, "blur_samples", out.blur_samples, where);
  r.read(node, "texture_crop_px", out.texture_crop_px, where);
  if (const YAML::Node image = node["texture_image"]) {
    r.read(node, "texture_image", out.texture_image, where);
    if (!out.texture_image.empty()) {
      std::filesystem::path path(out.texture_image);
      if (path.is_relative() && !r.base_dir().empty()) {
        path = std::filesystem::path(r.base_dir()) / path;
      }
      std::error_code ec;
      const std::filesystem::path absolute = std::filesystem::weakly_canonical(path, ec);
      out.texture_image = ec ? path.string() : absolute.string();
    }
  }
}

void emit_impairments(YAML::Emitter& e, const Impairments& impairments) {
  if (is_ideal(impairments)) {
    return;
  }
  const Impairments ideal;
  e << YAML::Key << "impairments" << YAML::Value << YAML::BeginMap;
  emit_view(e, "left", impairments.left);
  emit_view(e, "right", impairments.right);
  const SensorNoise& noise = impairments.noise;
  if (noise.full_well_e != ideal.noise.full_well_e ||
      noise.read_noise_e != ideal.noise.read_noise_e) {
    e << YAML::Key << "noise" << YAML::Value << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "full_well_e" << YAML::Value << shortest_text(noise.full_well_e);
    e << YAML::Key << "read_noise_e" << YAML::Value << shortest_text(noise.read_noise_e);
    e << YAML::EndMap;
  }
  const ExposureSteps& steps = impairments.exposure_steps;
  if (steps.every_s != ideal.exposure_steps.every_s || steps.step != ideal.exposure_steps.step ||
      steps.right_lag_frames != ideal.exposure_steps.right_lag_frames) {
    e << YAML::Key << "exposure_steps" << YAML::Value << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "every_s" << YAML::Value << shortest_text(steps.every_s);
    e << YAML::Key << "step" << YAML::Value << shortest_text(steps.step);
    e << YAML::Key << "right_lag_frames" << YAML::Value << steps.right_lag_frames;
    e << YAML::EndMap;
  }
  for (const Field& field : kFields) {
    if (impairments.*field.member != ideal.*field.member) {
      e << YAML::Key << field.key << YAML::Value << shortest_text(impairments.*field.member);
    }
  }
  if (impairments.blur_samples != ideal.blur_samples) {
    e << YAML::Key << "blur_samples" << YAML::Value << impairments.blur_samples;
  }
  if (!impairments.texture_image.empty()) {
    e << YAML::Key << "texture_image" << YAML::Value << impairments.texture_image;
  }
  if (!impairments.texture_crop_px.empty()) {
    e << YAML::Key << "texture_crop_px" << YAML::Value << YAML::Flow << impairments.texture_crop_px;
  }
  e << YAML::EndMap;
}

}  // namespace stepguard::scenegen
