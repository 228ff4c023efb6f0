#include "tools/scenegen/impairment_matrix.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <system_error>

namespace stepguard::scenegen {

namespace {

// The real photograph the texture axis tiles the world with: the terrazzo floor and the
// green stair carpet of the Kinect v2 staircase frame (shared data's real/kinect2-stairs),
// cropped clear of the step edges, the shadow and the cable.
constexpr const char* kStairsPhoto = "real/kinect2-stairs/0000_color.png";

void photo_texture(Scene& scene, const std::string& data_dir, std::vector<int> crop) {
  // Canonical, as a scene file's path is read back (impairments_yaml.h).
  std::error_code ec;
  const std::filesystem::path path = std::filesystem::path(data_dir) / kStairsPhoto;
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(path, ec);
  scene.impairments.texture_image = ec ? path.string() : canonical.string();
  scene.impairments.texture_crop_px = std::move(crop);
  scene.impairments.texture_m_per_px = 0.001;  // the colour camera's scale at the floor
}

// A right camera's radial k1 that shifts its image by bend_px at the ends of the middle
// row: the floor's disparity there bends by as much (f k1 x^3 at x = half the width / f).
double k1_for_bend(const Rig& rig, double bend_px) {
  const double x_edge = 0.5 * rig.width / rig.focal_px;
  return bend_px / (rig.focal_px * x_edge * x_edge * x_edge);
}

// The right camera's roll that moves its rows by edge_px at the image's left and right ends.
double roll_for_edge_rows(const Rig& rig, double edge_px) {
  return std::atan(edge_px / (0.5 * rig.width)) * 180.0 / std::numbers::pi;
}

ImpairmentLevel level(const char* severity, std::string label,
                      std::function<void(Scene&, const std::string&)> apply) {
  return {severity, std::move(label), std::move(apply)};
}

// The three levels of one axis from its values at mild, target and severe.
template <typename Apply>
std::vector<ImpairmentLevel> levels(const double (&values)[3], const std::string& unit,
                                    double label_scale, Apply apply) {
  const char* names[3] = {"mild", "target", "severe"};
  std::vector<ImpairmentLevel> out;
  for (int i = 0; i < 3; ++i) {
    const double v = values[i];
    char text[32];
    std::snprintf(text, sizeof(text), "%.4g", v * label_scale);
    out.push_back(level(names[i], text + unit,
                        [apply, v](Scene& scene, const std::string&) { apply(scene, v); }));
  }
  return out;
}

std::vector<ImpairmentAxis> make_axes() {
  std::vector<ImpairmentAxis> axes;
  axes.push_back({"row-offset", "the right view's rows lower by a constant (vertical misalignment)",
                  levels({0.5, 1.0, 2.0}, " px", 1.0,
                         [](Scene& s, double v) { s.impairments.right.cy_px = v; })});
  axes.push_back({"row-skew",
                  "the right view turned about its axis: rows off by this at the image ends",
                  levels({0.5, 1.0, 2.0}, " px", 1.0, [](Scene& s, double v) {
                    s.impairments.right.roll_deg = roll_for_edge_rows(s.rig, v);
                  })});
  axes.push_back({"distortion",
                  "residual radial distortion in the right view: the floor's disparity bends "
                  "by this at the image's left and right ends",
                  levels({0.25, 0.5, 1.0}, " px", 1.0, [](Scene& s, double v) {
                    s.impairments.right.k1 = k1_for_bend(s.rig, v);
                  })});
  axes.push_back({"focal-mismatch", "the right camera's focal length longer than calibrated",
                  levels({0.0025, 0.005, 0.01}, " %", 100.0,
                         [](Scene& s, double v) { s.impairments.right.focal_scale = 1.0 + v; })});
  axes.push_back({"principal-point", "the right camera's principal point off in columns",
                  levels({0.25, 0.5, 1.0}, " px", 1.0,
                         [](Scene& s, double v) { s.impairments.right.cx_px = v; })});
  axes.push_back({"gain", "the right view darker (sensor gain)",
                  levels({0.1, 0.25, 0.5}, " %", 100.0,
                         [](Scene& s, double v) { s.impairments.right.gain = 1.0 - v; })});
  axes.push_back({"gamma", "the right view's tone curve different",
                  levels({1.1, 1.25, 1.5}, "", 1.0,
                         [](Scene& s, double v) { s.impairments.right.gamma = v; })});
  axes.push_back({"vignetting", "brightness lost in the corners, the right lens a third worse",
                  levels({0.15, 0.3, 0.5}, " %", 100.0, [](Scene& s, double v) {
                    s.impairments.left.vignetting = v;
                    s.impairments.right.vignetting = std::min(0.9, v * 4.0 / 3.0);
                  })});
  axes.push_back({"exposure-steps",
                  "auto-exposure steps every 1.5 s, the right camera a frame late",
                  levels({0.1, 0.2, 0.4}, " %", 100.0, [](Scene& s, double v) {
                    s.impairments.exposure_steps = {1.5, v, 1};
                  })});
  axes.push_back({"sensor-noise",
                  "shot and read noise, fixed-pattern gain and offset: the full well in electrons",
                  levels({20000.0, 6000.0, 2000.0}, " e-", 1.0, [](Scene& s, double v) {
                    const double poorness = 6000.0 / v;  // 0.3, 1, 3
                    s.impairments.noise = {v, 4.0 * std::sqrt(poorness) + 2.0};
                    for (ViewImpairment* view : {&s.impairments.left, &s.impairments.right}) {
                      view->prnu = 0.01 * poorness;
                      view->dsnu_grey = 1.0 * poorness;
                    }
                  })});
  axes.push_back({"motion-blur", "the shutter open this long while the rig walks and sways",
                  levels({1.0 / 120.0, 1.0 / 60.0, 1.0 / 30.0}, " ms", 1000.0,
                         [](Scene& s, double v) { s.impairments.exposure_s = v; })});
  axes.push_back({"rolling-shutter", "rows read out one after another over this time",
                  levels({0.010, 0.020, 0.033}, " ms", 1000.0,
                         [](Scene& s, double v) { s.impairments.readout_s = v; })});
  axes.push_back(
      {"texture",
       "real photographs on the floor and steps: terrazzo, stair carpet, carpet in dim light",
       {level("mild", "terrazzo",
              [](Scene& s, const std::string& data) {
                photo_texture(s, data, {1520, 30, 390, 300});
              }),
        level("target", "carpet",
              [](Scene& s, const std::string& data) {
                photo_texture(s, data, {400, 110, 800, 230});
              }),
        level("severe", "dim carpet", [](Scene& s, const std::string& data) {
          photo_texture(s, data, {400, 110, 800, 230});
          s.impairments.left.gain = s.impairments.right.gain = 0.4;
          s.impairments.noise = {6000.0, 6.0};
        })}});
  axes.push_back({"baseline", "a shorter baseline than the seed rig's 12 cm",
                  levels({0.06, 0.03, 0.02}, " mm", 1000.0,
                         [](Scene& s, double v) { s.rig.baseline_m = v; })});
  axes.push_back(
      {"wide-lens",
       "a shorter focal length (the seed rig's times this): a wider view, fewer "
       "pixels per degree",
       levels({0.8, 0.65, 0.5}, " f", 1.0, [](Scene& s, double v) { s.rig.focal_px *= v; })});
  // The done-when levels together (issue 23): the real rig is all of them at once.
  axes.push_back({"combined",
                  "row offset 1 px, distortion 0.5 px, gain 25 %, baseline 30 mm, terrazzo, "
                  "1/60 s blur, together",
                  {level("target", "all six", [](Scene& s, const std::string& data) {
                    s.impairments.right.cy_px = 1.0;
                    s.impairments.right.k1 = k1_for_bend(s.rig, 0.5);
                    s.impairments.right.gain = 0.75;
                    s.rig.baseline_m = 0.03;
                    photo_texture(s, data, {1520, 30, 390, 300});
                    s.impairments.exposure_s = 1.0 / 60.0;
                  })}});
  return axes;
}

}  // namespace

std::vector<std::string> impairment_severities() {
  return {"mild", "target", "severe"};
}

const std::vector<ImpairmentAxis>& impairment_axes() {
  static const std::vector<ImpairmentAxis> axes = make_axes();
  return axes;
}

void apply_impairment(Scene& scene, const std::string& spec, const std::string& shared_data_dir) {
  const std::size_t equals = spec.find('=');
  const std::string name = spec.substr(0, equals);
  const std::string severity = equals == std::string::npos ? "target" : spec.substr(equals + 1);
  std::string known;
  for (const ImpairmentAxis& axis : impairment_axes()) {
    known += (known.empty() ? "" : ", ") + axis.name;
    if (axis.name != name) {
      continue;
    }
    std::string severities;
    for (const ImpairmentLevel& level : axis.levels) {
      severities += (severities.empty() ? "" : ", ") + level.severity;
      if (level.severity == severity) {
        level.apply(scene, shared_data_dir);
        scene.name += "+" + name + "-" + severity;
        scene.description += "; impaired: " + axis.description + ", " + level.label;
        validate(scene);
        return;
      }
    }
    throw SceneError("--impair " + spec + ": no severity '" + severity + "' (known: " + severities +
                     ")");
  }
  throw SceneError("--impair " + spec + ": unknown impairment '" + name + "' (known: " + known +
                   ")");
}

}  // namespace stepguard::scenegen
