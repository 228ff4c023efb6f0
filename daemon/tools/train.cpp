#include "daemon/tools/train.h"

#include <cmath>
#include <cstdio>
#include <map>

#include "daemon/service.h"
#include "daemon/tools/eval.h"
#include "daemon/tools/labelled_replay.h"
#include "drivers/file_io.h"
#include "pipeline/evaluation/threshold_training.h"

namespace stepguard {

namespace {

void print_thresholds(const Thresholds& t, double camera_height_m) {
  std::printf("T_Gl %.2f m (margin %.2f)  T_Rl %.3f  |  T_Gu %.2f m (margin %.2f)  T_Ru %.3f",
              camera_height_m + t.lower.margin_m, t.lower.margin_m, t.lower.ratio,
              camera_height_m + t.upper.margin_m, t.upper.margin_m, t.upper.ratio);
}

}  // namespace

int run_train(const Config& config, const TrainRequest& request) {
  apply_process_settings(config);
  const auto groups = scene_groups(request.sequences, request.groups);
  for (const auto& [name, dirs] : groups) {
    if (dirs.size() < 2) {
      std::fprintf(stderr,
                   "stepguard train: group %s: cross-validation needs at least two scenes\n",
                   name.c_str());
      return 2;
    }
  }
  if (groups.empty()) {
    std::fprintf(stderr, "stepguard train: name labelled recordings or --group\n");
    return 2;
  }
  TrainingParams params = default_training_params(
      config.mount.camera_height_m, config.dropoff.histogram_bin_m, config.dropoff.min_valid_share);
  if (request.criterion == "balanced") {
    params.criterion = TrainingCriterion::kBalancedAccuracy;
  } else if (request.criterion != "accuracy") {
    std::fprintf(stderr, "stepguard train: --criterion %s: use accuracy or balanced\n",
                 request.criterion.c_str());
    return 2;
  }
  // Each recording is run once, however many groups hold it.
  std::map<std::string, TrainingScene> scenes;
  for (const auto& [name, dirs] : groups) {
    for (const std::string& dir : dirs) {
      if (scenes.count(dir) != 0) {
        continue;
      }
      TrainingScene scene;
      scene.name = replay_labelled(config, dir, [&](const LabelledFrame& f) {
        if (f.labelled) {
          scene.frames.push_back({f.label, f.stages.classifier().lower_histogram(),
                                  f.stages.classifier().upper_histogram()});
        }
      });
      scenes.emplace(dir, std::move(scene));
    }
  }

  std::printf("stepguard train at %dx%d, criterion %s, %zu scenes in %zu groups\n",
              config.rectifier.width_px, config.rectifier.height_px, request.criterion.c_str(),
              scenes.size(), groups.size());
  for (const auto& [group_name, dirs] : groups) {
    std::vector<TrainingScene> members;
    for (const std::string& dir : dirs) {
      members.push_back(scenes.at(dir));
    }
    std::printf(
        "\ngroup %s: leave-one-scene-out cross-validation (thresholds trained without "
        "the scene):\n",
        group_name.c_str());
    const std::vector<Fold> folds = leave_one_scene_out(members, params);
    std::vector<const ConfusionMatrix*> held_out;
    for (const Fold& fold : folds) {
      std::printf("  %-28s ", fold.held_out.c_str());
      print_thresholds(fold.thresholds, params.camera_height_m);
      const BinaryRates others = rates_of(fold.held_out_result.danger_vs_others());
      const BinaryRates safe = rates_of(fold.held_out_result.danger_vs_safe());
      std::printf(
          "\n  %-28s held out: danger vs others ACC %.3f TPR %.3f FPR %.3f; danger vs "
          "safe ACC %.3f TPR %.3f FPR %.3f\n",
          "", others.acc, others.tpr, others.fpr, safe.acc, safe.tpr, safe.fpr);
      held_out.push_back(&fold.held_out_result);
    }
    std::printf("  cross-validated, mean +- standard error over held-out scenes:\n");
    print_spread_over_scenes(held_out);
  }

  std::vector<const TrainingScene*> all;
  for (const auto& [dir, scene] : scenes) {
    all.push_back(&scene);
  }
  const Thresholds final_thresholds = train_thresholds(all, params);
  std::printf("\ntrained on all scenes: ");
  print_thresholds(final_thresholds, params.camera_height_m);
  std::printf("\n  training score: lower band %.4f, upper band %.4f\n",
              final_thresholds.lower_score, final_thresholds.upper_score);

  if (!request.write_path.empty()) {
    AtomicFile file(request.write_path);
    std::fprintf(
        file.stream(),
        "# Drop-off thresholds trained by `stepguard train` (criterion %s) on %zu scenes.\n"
        "# Layer it over the site config: stepguard run -c stepguard.yaml -c THIS_FILE\n"
        "dropoff:\n"
        "  t_gl_margin_m: %.3f\n  t_rl: %.4f\n  t_gu_margin_m: %.3f\n  t_ru: %.4f\n",
        request.criterion.c_str(), scenes.size(), final_thresholds.lower.margin_m,
        final_thresholds.lower.ratio, final_thresholds.upper.margin_m,
        final_thresholds.upper.ratio);
    file.commit();
    std::printf("wrote %s\n", request.write_path.c_str());
  }
  return 0;
}

}  // namespace stepguard
