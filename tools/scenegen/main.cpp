// stepguard-scenegen: renders synthetic stereo walks (EuRoC layout, with labels) from a
// named preset or a scene file.

#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tools/scenegen/impairment_matrix.h"
#include "tools/scenegen/presets.h"
#include "tools/scenegen/scene_yaml.h"
#include "tools/scenegen/sequence.h"

namespace {

constexpr int kExitError = 2;

}  // namespace

int main(int argc, char** argv) {
  using namespace stepguard::scenegen;

  CLI::App app{
      "Renders a synthetic rectified stereo walk over curbs and descending stairs, in the "
      "EuRoC/ASL layout with per-frame safe/warning/danger labels."};
  std::string preset_name;
  std::string scene_file;
  std::string out_dir;
  bool list = false;
  std::optional<int> width;
  std::optional<int> height;
  bool ground_truth = false;
  bool tum_rgbd = false;
  bool pgm_views = false;
  std::optional<std::uint64_t> seed;
  std::optional<int> frames;
  std::vector<std::string> settings;
  std::vector<std::string> impairments;
  bool list_impairments = false;
  std::string shared_data_dir = kSharedDataDir;

  auto* preset_opt =
      app.add_option("--preset", preset_name, "Render the named preset (see --list)");
  auto* scene_opt = app.add_option("--scene", scene_file, "Render the scene described by FILE.yaml")
                        ->check(CLI::ExistingFile);
  auto* list_opt = app.add_flag("--list", list, "List the presets and exit");
  preset_opt->excludes(scene_opt)->excludes(list_opt);
  scene_opt->excludes(list_opt);
  app.add_option("--out", out_dir, "Output directory (created if missing)");
  app.add_option("--width", width, "Image width; the focal length scales with the height")
      ->check(CLI::Range(16, 8192));
  app.add_option("--height", height, "Image height; the focal length scales with it")
      ->check(CLI::Range(16, 8192));
  app.add_flag("--ground-truth", ground_truth,
               "Also write ground_truth/disparity/<t_ns>.png (16-bit, disparity * 256)");
  app.add_flag("--tum-rgbd", tum_rgbd,
               "Also write the walk as a depth camera's TUM RGB-D sequence (depth.txt, "
               "16-bit PNG, 5000 per metre)");
  app.add_flag("--pgm-views", pgm_views,
               "Write the camera views as binary PGM instead of PNG (read with no decoding; "
               "twice the disk)");
  app.add_option("--seed", seed, "Texture and noise seed (same seed, same output)");
  app.add_option("--frames", frames, "Write at most N frames")->check(CLI::PositiveNumber);
  app.add_option("--impair", impairments,
                 "Impair the rig, AXIS=SEVERITY (mild, target or severe; see "
                 "--list-impairments); repeatable, applied after --width/--height");
  app.add_option("--shared-data", shared_data_dir,
                 "Where --impair texture reads its real photographs (default: ../shared/data)");
  app.add_flag("--list-impairments", list_impairments,
               "List the impairment axes and their levels (the robustness matrix) and exit");
  app.add_option("--set", settings,
                 "Change one scene setting, KEY=VALUE in the scene file's terms (e.g. "
                 "impairments.right.cy_px=1.0 or rig.baseline_m=0.03); repeatable, applied in "
                 "order after --impair");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitError;
  }

  try {
    if (list_impairments) {
      for (const ImpairmentAxis& axis : impairment_axes()) {
        for (const ImpairmentLevel& level : axis.levels) {
          std::cout << axis.name << ' ' << level.severity << ' ' << level.label << '\n';
        }
      }
      return 0;
    }
    if (list) {
      for (const std::string& name : preset_names()) {
        std::cout << name << "  " << preset(name).description << '\n';
      }
      return 0;
    }
    if (preset_name.empty() == scene_file.empty()) {
      std::cerr << "stepguard-scenegen: give one of --preset NAME, --scene FILE or --list "
                   "(see --help)\n";
      return kExitError;
    }
    if (out_dir.empty()) {
      std::cerr << "stepguard-scenegen: --out DIR is required\n";
      return kExitError;
    }
    Scene scene = preset_name.empty() ? load_scene_yaml(scene_file) : preset(preset_name);
    if (width || height) {
      // One of the two alone keeps the aspect ratio.
      const int w = width ? *width : *height * scene.rig.width / scene.rig.height;
      const int h = height ? *height : *width * scene.rig.height / scene.rig.width;
      set_resolution(scene, w, h);
    }
    for (const std::string& spec : impairments) {
      apply_impairment(scene, spec, shared_data_dir);
    }
    for (const std::string& setting : settings) {
      scene = apply_setting(scene, setting);
    }
    if (ground_truth) {
      scene.output.ground_truth = true;
    }
    if (tum_rgbd) {
      scene.output.tum_rgbd = true;
    }
    if (pgm_views) {
      scene.output.pgm_views = true;
    }
    if (seed) {
      scene.seed = *seed;
    }
    if (frames) {
      scene.output.max_frames = *frames;
    }
    const SequenceSummary summary = write_sequence(scene, out_dir);
    std::cout << summary_line(scene, summary, out_dir) << '\n';
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "stepguard-scenegen: error: " << e.what() << '\n';
    return kExitError;
  }
}
