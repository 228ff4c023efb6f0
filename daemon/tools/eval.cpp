#include "daemon/tools/eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "daemon/service.h"
#include "daemon/tools/eval_report.h"
#include "daemon/tools/eval_scene.h"
#include "daemon/tools/json_rates.h"
#include "daemon/tools/resolution_study.h"
#include "daemon/tools/robustness_matrix.h"
#include "drivers/file_io.h"
#include "drivers/image_files.h"
#include "pipeline/evaluation/classification_metrics.h"
#include "pipeline/stereo/stereo_matcher.h"

namespace stepguard {

namespace {

namespace fs = std::filesystem;

void print_rates(const char* name, const BinaryRates& r) {
  std::printf("  %-18s ACC %6.3f  TPR %6.3f  FPR %6.3f  FNR %6.3f  TNR %6.3f  PPV %6.3f\n", name,
              r.acc, r.tpr, r.fpr, r.fnr, r.tnr, r.ppv);
}

void print_matrix(const ConfusionMatrix& m) {
  std::printf("  %-10s %8s %8s %8s %8s\n", "label", "unknown", "safe", "warning", "danger");
  for (const DropOffState label :
       {DropOffState::kSafe, DropOffState::kWarning, DropOffState::kDanger}) {
    std::printf("  %-10s", std::string(to_string(label)).c_str());
    for (const DropOffState p : {DropOffState::kUnknown, DropOffState::kSafe,
                                 DropOffState::kWarning, DropOffState::kDanger}) {
      std::printf(" %8llu", static_cast<unsigned long long>(m.count(label, p)));
    }
    std::printf("\n");
  }
}

// Scores the matcher on one rectified pair with ground truth, searching 0 .. the largest
// ground-truth disparity, with the SAD window the config gives (auto: 9 px per 320 px).
int score_pair(const Config& config, const std::string& spec, const std::string& disparity_dir,
               std::vector<StereoRow>& rows) {
  std::vector<std::string> parts;
  std::stringstream fields(spec);
  for (std::string part; std::getline(fields, part, ',');) {
    parts.push_back(part);
  }
  double scale = 0.0;
  if (parts.size() == 4) {
    scale = std::atof(parts[3].c_str());
  }
  if (parts.size() != 4 || !(scale > 0.0)) {
    std::fprintf(stderr, "stepguard eval: --pair %s: expected LEFT,RIGHT,GROUND_TRUTH,SCALE\n",
                 spec.c_str());
    return 2;
  }
  std::string errors[3];
  const cv::Mat left = read_grey_image(parts[0], GreyDepth::k8Bit, errors[0]);
  const cv::Mat right = read_grey_image(parts[1], GreyDepth::k8Bit, errors[1]);
  const cv::Mat raw = read_grey_image(parts[2], GreyDepth::kAsStored, errors[2]);
  for (std::size_t i = 0; i < 3; ++i) {
    const cv::Mat& m = i == 0 ? left : i == 1 ? right : raw;
    if (m.empty()) {
      std::fprintf(stderr, "stepguard eval: %s: cannot read the image: %s\n", parts[i].c_str(),
                   errors[i].c_str());
      return 1;
    }
  }
  if (left.size() != right.size() || left.size() != raw.size()) {
    std::fprintf(stderr, "stepguard eval: --pair %s: images differ in size\n", spec.c_str());
    return 1;
  }
  cv::Mat gt;
  raw.convertTo(gt, CV_32F, 1.0 / scale);
  double max_gt = 0.0;
  cv::minMaxLoc(gt, nullptr, &max_gt);
  DisparityRange range;
  range.min_disparity_px = 0;
  range.num_disparities = std::max(16, (static_cast<int>(std::ceil(max_gt)) + 1 + 15) / 16 * 16);
  range.block_size_px =
      config.matcher.block_size_px > 0
          ? config.matcher.block_size_px
          : std::clamp(static_cast<int>(std::lround(9.0 * left.cols / 320.0)) | 1, 5, 21);
  StereoMatcher matcher(config.matcher, range, left.size());
  cv::Mat disparity;
  matcher.compute(left, right, disparity);
  cv::Mat roi_mask = cv::Mat::zeros(left.size(), CV_8UC1);
  roi_mask(matcher.valid_roi()).setTo(255);
  const DisparityScore all = score_disparity(disparity, 0, gt);
  const DisparityScore matchable = score_disparity(disparity, 0, gt, roi_mask);
  // A pair has no tracked floor: the guided engine then searches the whole range, as the
  // service does while the ground is lost, and says so.
  std::printf("%s: %dx%d, disparities 0..%d, SAD %dx%d, %s\n", parts[0].c_str(), left.cols,
              left.rows, range.num_disparities - 1, range.block_size_px, range.block_size_px,
              config.matcher.engine == MatcherEngine::kGuidedBm
                  ? "guided-bm over the whole range (a pair has no tracked floor to guide it)"
                  : "the configured engine");
  if (!disparity_dir.empty()) {
    cv::Mat scaled;
    // 1/16 px to 1/256 px; the invalid (negative) become 0.
    cv::max(disparity, 0, scaled);
    scaled.convertTo(scaled, CV_16U, 16.0);
    std::error_code error;
    fs::create_directories(disparity_dir, error);
    const fs::path out =
        fs::path(disparity_dir) / (fs::path(parts[0]).parent_path().filename().string() + "-" +
                                   fs::path(parts[0]).stem().string() + "-disparity.png");
    try {
      const std::vector<std::uint8_t> png = encode_png(scaled);
      write_file_atomically(
          out.string(), std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "stepguard eval: --write-disparity: cannot write %s: %s\n",
                   out.string().c_str(), e.what());
      return 1;
    }
    std::printf("  disparity (x 256, 16-bit PNG): %s\n", out.string().c_str());
  }
  std::printf(
      "  all ground truth:  bad1 %.4f  bad2 %.4f  bad2 (missing = bad) %.4f  MAE %.3f px  "
      "density %.3f\n",
      all.bad1, all.bad2, all.bad2_all, all.mean_abs_error_px, all.density);
  std::printf(
      "  matchable columns: bad1 %.4f  bad2 %.4f  bad2 (missing = bad) %.4f  MAE %.3f px  "
      "density %.3f\n",
      matchable.bad1, matchable.bad2, matchable.bad2_all, matchable.mean_abs_error_px,
      matchable.density);
  rows.push_back({std::filesystem::path(parts[0]).parent_path().filename().string() + "/" +
                      std::filesystem::path(parts[0]).filename().string(),
                  left.cols, left.rows, all.bad1, all.bad2, all.mean_abs_error_px, all.density});
  return 0;
}

void print_scene(const SceneResult& s) {
  std::printf("\n%s (%llu frames)\n", s.name.c_str(),
              static_cast<unsigned long long>(s.matrix.frames()));
  print_matrix(s.matrix);
  print_rates("danger vs others", rates_of(s.matrix.danger_vs_others()));
  print_rates("danger vs safe", rates_of(s.matrix.danger_vs_safe()));
  if (s.stereo.frames > 0) {
    std::printf(
        "  stereo (%llu frames with ground truth): bad1 %.4f  bad2 %.4f  MAE %.3f px  "
        "density %.3f\n",
        static_cast<unsigned long long>(s.stereo.frames), s.stereo.per_estimate(s.stereo.bad1),
        s.stereo.per_estimate(s.stereo.bad2), s.stereo.per_estimate(s.stereo.error),
        s.stereo.density());
  }
}

// A group's figures: its frames pooled, and each measure's mean and standard error over its
// scenes (the paper's error bars).
ConfusionMatrix print_group(const std::string& name, const std::vector<const SceneResult*>& group) {
  ConfusionMatrix pooled;
  std::vector<const ConfusionMatrix*> matrices;
  for (const SceneResult* s : group) {
    pooled.add(s->matrix);
    matrices.push_back(&s->matrix);
  }
  std::printf("\ngroup %s: %zu scenes, frames pooled (%llu frames)\n", name.c_str(), group.size(),
              static_cast<unsigned long long>(pooled.frames()));
  print_matrix(pooled);
  print_rates("danger vs others", rates_of(pooled.danger_vs_others()));
  print_rates("danger vs safe", rates_of(pooled.danger_vs_safe()));
  std::printf("  mean +- standard error over the group's scenes:\n");
  print_spread_over_scenes(matrices);
  return pooled;
}

void json_scene(std::FILE* out, const SceneResult& s) {
  std::fprintf(out, "{\"name\":\"%s\",\"frames\":%llu,", s.name.c_str(),
               static_cast<unsigned long long>(s.matrix.frames()));
  json_rates(out, "danger_vs_others", rates_of(s.matrix.danger_vs_others()));
  std::fprintf(out, ",");
  json_rates(out, "danger_vs_safe", rates_of(s.matrix.danger_vs_safe()));
  if (s.stereo.frames > 0) {
    std::fprintf(out, ",\"stereo\":{\"bad1\":%.6f,\"bad2\":%.6f,\"mae_px\":%.6f,\"density\":%.6f}",
                 s.stereo.per_estimate(s.stereo.bad1), s.stereo.per_estimate(s.stereo.bad2),
                 s.stereo.per_estimate(s.stereo.error), s.stereo.density());
  }
  std::fprintf(out, "}");
}

// The per-scene and per-group results as JSON ("-" = stdout).
int write_json(const Config& config, const std::string& path, const std::vector<StereoRow>& pairs,
               const std::vector<std::string>& order,
               const std::map<std::string, SceneResult>& scenes,
               const std::vector<NamedMatrix>& groups,
               const std::vector<RobustnessMatrix>& robustness) {
  OutputFile file(path);
  std::FILE* out = file.stream();
  std::fprintf(out, "{\"width\":%d,\"height\":%d,\"pairs\":[", config.rectifier.width_px,
               config.rectifier.height_px);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const StereoRow& p = pairs[i];
    std::fprintf(out,
                 "%s{\"name\":\"%s\",\"width\":%d,\"height\":%d,\"bad1\":%.6f,\"bad2\":%.6f,"
                 "\"mae_px\":%.6f,\"density\":%.6f}",
                 i ? "," : "", p.name.c_str(), p.width_px, p.height_px, p.bad1, p.bad2,
                 p.mean_abs_error_px, p.density);
  }
  std::fprintf(out, "],\"scenes\":[");
  for (std::size_t i = 0; i < order.size(); ++i) {
    std::fprintf(out, "%s", i ? "," : "");
    json_scene(out, scenes.at(order[i]));
  }
  std::fprintf(out, "],\"groups\":[");
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::fprintf(out, "%s{\"name\":\"%s\",\"frames\":%llu,", g ? "," : "", groups[g].name.c_str(),
                 static_cast<unsigned long long>(groups[g].matrix.frames()));
    json_rates(out, "danger_vs_others", rates_of(groups[g].matrix.danger_vs_others()));
    std::fprintf(out, ",");
    json_rates(out, "danger_vs_safe", rates_of(groups[g].matrix.danger_vs_safe()));
    std::fprintf(out, "}");
  }
  std::fprintf(out, "],\"robustness\":[");
  for (std::size_t i = 0; i < robustness.size(); ++i) {
    std::fprintf(out, "%s", i ? "," : "");
    json_matrix(out, robustness[i]);
  }
  std::fprintf(out, "]}\n");
  file.finish();
  return 0;
}

}  // namespace

void print_spread_over_scenes(const std::vector<const ConfusionMatrix*>& scenes) {
  std::vector<double> per_scene[2][6];  // [problem][measure]
  for (const ConfusionMatrix* m : scenes) {
    const BinaryRates rates[2] = {rates_of(m->danger_vs_others()), rates_of(m->danger_vs_safe())};
    for (int p = 0; p < 2; ++p) {
      const double values[6] = {rates[p].acc, rates[p].tpr, rates[p].fpr,
                                rates[p].fnr, rates[p].tnr, rates[p].ppv};
      for (int k = 0; k < 6; ++k) {
        per_scene[p][k].push_back(values[k]);
      }
    }
  }
  const char* measures[6] = {"ACC", "TPR", "FPR", "FNR", "TNR", "PPV"};
  const char* problems[2] = {"danger vs others", "danger vs safe"};
  for (int p = 0; p < 2; ++p) {
    std::printf("  %-18s", problems[p]);
    for (int k = 0; k < 6; ++k) {
      const MeanAndError e = mean_and_error(per_scene[p][k]);
      std::printf(" %s %.3f+-%.3f", measures[k], e.mean, e.standard_error);
    }
    std::printf("\n");
  }
}

std::vector<std::pair<std::string, std::vector<std::string>>> scene_groups(
    const std::vector<std::string>& loose, const std::vector<std::string>& specs) {
  std::vector<std::pair<std::string, std::vector<std::string>>> groups;
  if (!loose.empty()) {
    groups.emplace_back("all", loose);
  }
  for (const std::string& spec : specs) {
    const auto equals = spec.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw std::invalid_argument("--group " + spec + ": expected NAME=DIR[,DIR...]");
    }
    std::vector<std::string> dirs;
    std::stringstream list(spec.substr(equals + 1));
    for (std::string dir; std::getline(list, dir, ',');) {
      if (!std::filesystem::is_directory(dir)) {
        throw std::invalid_argument("--group " + spec.substr(0, equals) + ": " + dir +
                                    ": not a folder");
      }
      dirs.push_back(dir);
    }
    if (dirs.empty()) {
      throw std::invalid_argument("--group " + spec + ": no recordings");
    }
    groups.emplace_back(spec.substr(0, equals), std::move(dirs));
  }
  return groups;
}

int run_eval(const Config& config, const EvalRequest& request) {
  apply_process_settings(config);
  std::vector<StereoRow> stereo_rows;  // real pairs first, then scenes with ground truth
  for (const std::string& pair : request.pairs) {
    if (const int status = score_pair(config, pair, request.write_disparity_dir, stereo_rows);
        status != 0) {
      return status;
    }
  }
  const auto groups = scene_groups(request.sequences, request.groups);
  const std::vector<ImpairedWalks> impaired = parse_impaired(request.impaired);
  if (groups.empty()) {
    if (!request.report_dir.empty()) {
      std::fprintf(stderr, "stepguard eval: --report needs labelled recordings or --group\n");
      return 2;
    }
    std::vector<RobustnessMatrix> matrices;
    if (!impaired.empty()) {
      matrices = run_robustness(config, impaired, request.matrix_resolutions);
      for (const RobustnessMatrix& m : matrices) {
        print_matrix(m);
      }
    }
    if (!request.json_path.empty()) {
      return write_json(config, request.json_path, stereo_rows, {}, {}, {}, matrices);
    }
    return 0;
  }
  // Each recording is run once, however many groups hold it.
  std::vector<std::string> order;
  for (const auto& [name, dirs] : groups) {
    for (const std::string& dir : dirs) {
      if (std::find(order.begin(), order.end(), dir) == order.end()) {
        order.push_back(dir);
      }
    }
  }
  const bool reporting = !request.report_dir.empty();
  ResolutionStudy study;
  if (!request.resolutions.empty()) {
    try {
      study = run_resolution_study(config, order, request.resolutions, request.json_path);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "stepguard eval: %s\n", e.what());
      return 2;
    }
    if (!reporting) {
      return 0;
    }
    std::printf("\n");
  }

  WorstFrames worst(reporting ? 12 : 0);
  std::map<std::string, SceneResult> scenes;
  std::uint64_t mismatches = 0;
  for (const std::string& dir : order) {
    SceneResult scene = evaluate_scene(config, dir, reporting ? &worst : nullptr);
    mismatches += scene.curve_mismatches;
    scenes.emplace(dir, std::move(scene));
  }
  std::printf("stepguard eval at %dx%d: %zu scenes in %zu groups\n", config.rectifier.width_px,
              config.rectifier.height_px, scenes.size(), groups.size());
  for (const std::string& dir : order) {
    print_scene(scenes.at(dir));
  }
  std::vector<NamedMatrix> pooled;
  for (const auto& [name, dirs] : groups) {
    std::vector<const SceneResult*> members;
    for (const std::string& dir : dirs) {
      members.push_back(&scenes.at(dir));
    }
    pooled.push_back({name, print_group(name, members), dirs.size()});
  }
  std::vector<RobustnessMatrix> matrices;
  if (!impaired.empty()) {
    matrices = run_robustness(config, impaired, request.matrix_resolutions);
    for (const RobustnessMatrix& m : matrices) {
      print_matrix(m);
    }
  }
  if (!request.json_path.empty() && request.resolutions.empty()) {
    if (const int status =
            write_json(config, request.json_path, stereo_rows, order, scenes, pooled, matrices);
        status != 0) {
      return status;
    }
  }
  if (!reporting) {
    return 0;
  }

  if (mismatches > 0) {
    std::fprintf(stderr,
                 "stepguard eval: %llu frames are decided otherwise than Algorithm 2 on their "
                 "histograms: the report's curves do not describe them\n",
                 static_cast<unsigned long long>(mismatches));
  }
  EvalReport report;
  report.command = request.command;
  report.width_px = config.rectifier.width_px;
  report.height_px = config.rectifier.height_px;
  report.thresholds = configured_thresholds(config);
  report.params = curve_params(config);
  report.groups = pooled;
  for (const std::string& dir : order) {
    report.scenes.push_back({scenes.at(dir).name, scenes.at(dir).matrix, 1});
  }
  report.resolutions = study.rows;
  for (const std::string& dir : order) {
    const StereoTotals& t = scenes.at(dir).stereo;
    if (t.frames > 0) {
      stereo_rows.push_back({scenes.at(dir).name + " (" + std::to_string(t.frames) + " frames)",
                             config.rectifier.width_px, config.rectifier.height_px,
                             t.per_estimate(t.bad1), t.per_estimate(t.bad2),
                             t.per_estimate(t.error), t.density()});
    }
  }
  report.stereo = std::move(stereo_rows);
  report.robustness = std::move(matrices);
  if (!study.curve_sets.empty()) {
    report.curve_sets = std::move(study.curve_sets);
  } else {
    for (const auto& [name, dirs] : groups) {
      ReportCurveSet set{name, {}};
      for (const std::string& dir : dirs) {
        set.scenes.push_back(scenes.at(dir).frames);
      }
      report.curve_sets.push_back(std::move(set));
    }
  }
  report.worst = worst.frames();
  try {
    std::printf("\nreport: %s\n", write_report(request.report_dir, report).c_str());
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "stepguard eval: --report: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace stepguard
