#include "daemon/eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "daemon/labelled_replay.h"
#include "daemon/service.h"
#include "drivers/recording_error.h"
#include "pipeline/classification_metrics.h"
#include "pipeline/disparity_metrics.h"
#include "pipeline/stereo_matcher.h"

namespace stepguard {

namespace {

namespace fs = std::filesystem;

// Sums of disparity scores over frames, weighted by their pixels.
struct StereoTotals {
  std::uint64_t frames = 0, ground_truth = 0, estimated = 0;
  double bad1 = 0.0, bad2 = 0.0, error = 0.0;  // counts (rate x estimated pixels)

  void add(const DisparityScore& s) {
    ++frames;
    ground_truth += s.ground_truth_pixels;
    estimated += s.estimated_pixels;
    const auto n = static_cast<double>(s.estimated_pixels);
    bad1 += s.bad1 * n;
    bad2 += s.bad2 * n;
    error += s.mean_abs_error_px * n;
  }
  double per_estimate(double v) const {
    return estimated ? v / static_cast<double>(estimated) : std::nan("");
  }
  double density() const {
    return ground_truth ? static_cast<double>(estimated) / static_cast<double>(ground_truth)
                        : std::nan("");
  }
};

struct SceneResult {
  std::string name;
  ConfusionMatrix matrix;
  StereoTotals stereo;
  std::vector<double> cost_ms;  // match + perceive, per frame
};

// Ground-truth disparity of one frame (16-bit PNG, disparity x 256, 0 = none) at the
// working resolution: nearest-neighbour reduction, disparities scaled with the width.
cv::Mat ground_truth_at(const fs::path& file, const cv::Size& working) {
  const cv::Mat raw = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  if (raw.empty() || raw.type() != CV_16UC1) {
    throw RecordingError(file.string() + ": not a 16-bit ground-truth disparity PNG");
  }
  cv::Mat gt;
  raw.convertTo(gt, CV_32F, 1.0 / 256.0 * working.width / raw.cols);
  if (gt.size() != working) {
    cv::resize(gt, gt, working, 0, 0, cv::INTER_NEAREST);
  }
  return gt;
}

SceneResult evaluate(const Config& config, const std::string& dir) {
  SceneResult scene;
  const std::filesystem::path gt_dir = std::filesystem::path(dir) / "ground_truth" / "disparity";
  const bool has_gt = std::filesystem::is_directory(gt_dir);
  cv::Mat roi_mask;
  scene.name = replay_labelled(config, dir, [&](const LabelledFrame& f) {
    if (f.labelled) {
      scene.matrix.add(f.label, f.report.dropoff.state);
      scene.cost_ms.push_back(static_cast<double>(f.report.match_ns + f.report.perceive_ns) / 1e6);
    }
    const std::filesystem::path gt_file = gt_dir / (std::to_string(f.frame.t_ns) + ".png");
    if (has_gt && std::filesystem::exists(gt_file)) {
      if (roi_mask.empty()) {
        roi_mask = cv::Mat::zeros(f.stages.geometry().size, CV_8UC1);
        roi_mask(f.stages.matcher().valid_roi()).setTo(255);
      }
      // Scored where matching is possible at all (right of StereoBM's left margin).
      scene.stereo.add(
          score_disparity(f.disparity.disparity16, f.stages.matcher().range().min_disparity_px * 16,
                          ground_truth_at(gt_file, f.stages.geometry().size), roi_mask));
    }
  });
  return scene;
}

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

void json_rates(std::FILE* out, const char* name, const BinaryRates& r) {
  const auto v = [](double x) { return std::isnan(x) ? -1.0 : x; };  // -1: no such frames
  std::fprintf(out,
               "\"%s\":{\"acc\":%.6f,\"tpr\":%.6f,\"fpr\":%.6f,\"fnr\":%.6f,\"tnr\":%.6f,"
               "\"ppv\":%.6f}",
               name, v(r.acc), v(r.tpr), v(r.fpr), v(r.fnr), v(r.tnr), v(r.ppv));
}

// Scores the matcher on one rectified pair with ground truth, searching 0 .. the largest
// ground-truth disparity, with the SAD window the config gives (auto: 9 px per 320 px).
int score_pair(const Config& config, const std::string& spec) {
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
  const cv::Mat left = cv::imread(parts[0], cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(parts[1], cv::IMREAD_GRAYSCALE);
  const cv::Mat raw = cv::imread(parts[2], cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  for (std::size_t i = 0; i < 3; ++i) {
    const cv::Mat& m = i == 0 ? left : i == 1 ? right : raw;
    if (m.empty()) {
      std::fprintf(stderr, "stepguard eval: %s: cannot read the image\n", parts[i].c_str());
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
  std::printf("%s: %dx%d, disparities 0..%d, SAD %dx%d\n", parts[0].c_str(), left.cols, left.rows,
              range.num_disparities - 1, range.block_size_px, range.block_size_px);
  std::printf(
      "  all ground truth:  bad1 %.4f  bad2 %.4f  bad2 (missing = bad) %.4f  MAE %.3f px  "
      "density %.3f\n",
      all.bad1, all.bad2, all.bad2_all, all.mean_abs_error_px, all.density);
  std::printf(
      "  matchable columns: bad1 %.4f  bad2 %.4f  bad2 (missing = bad) %.4f  MAE %.3f px  "
      "density %.3f\n",
      matchable.bad1, matchable.bad2, matchable.bad2_all, matchable.mean_abs_error_px,
      matchable.density);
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

// The paper's resolution study (section 5.2, figures 8-10): the same scenes at each working
// resolution, with the pooled measures and the per-frame cost (match + perceive, one thread).
int run_resolution_study(
    const Config& config, const EvalRequest& request,
    const std::vector<std::pair<std::string, std::vector<std::string>>>& groups) {
  std::vector<std::string> dirs;
  for (const auto& [name, members] : groups) {
    for (const std::string& dir : members) {
      if (std::find(dirs.begin(), dirs.end(), dir) == dirs.end()) {
        dirs.push_back(dir);
      }
    }
  }
  std::printf("resolution study over %zu scenes (frames pooled)\n", dirs.size());
  std::printf("%-9s %8s | %-29s | %-29s | %9s %9s\n", "size", "frames",
              "danger vs others: ACC TPR FPR", "danger vs safe: ACC TPR FPR", "cost50 ms",
              "cost99 ms");
  std::FILE* json = nullptr;
  if (!request.json_path.empty()) {
    json = request.json_path == "-" ? stdout : std::fopen(request.json_path.c_str(), "w");
    if (json == nullptr) {
      std::fprintf(stderr, "stepguard eval: --json %s: cannot open for writing\n",
                   request.json_path.c_str());
      return 2;
    }
    std::fprintf(json, "{\"resolutions\":[");
  }
  bool first = true;
  for (const std::string& spec : request.resolutions) {
    int width = 0, height = 0;
    if (std::sscanf(spec.c_str(), "%dx%d", &width, &height) != 2 || width <= 0 || height <= 0) {
      std::fprintf(stderr, "stepguard eval: --resolution %s: expected WxH\n", spec.c_str());
      return 2;
    }
    Config c = config;
    c.rectifier.width_px = width;
    c.rectifier.height_px = height;
    ConfusionMatrix pooled;
    std::vector<double> cost;
    for (const std::string& dir : dirs) {
      const SceneResult scene = evaluate(c, dir);
      pooled.add(scene.matrix);
      cost.insert(cost.end(), scene.cost_ms.begin(), scene.cost_ms.end());
    }
    std::sort(cost.begin(), cost.end());
    const auto at = [&](double q) {
      return cost.empty()
                 ? 0.0
                 : cost[std::min(cost.size() - 1,
                                 static_cast<std::size_t>(q * static_cast<double>(cost.size())))];
    };
    const BinaryRates others = rates_of(pooled.danger_vs_others());
    const BinaryRates safe = rates_of(pooled.danger_vs_safe());
    std::printf(
        "%4dx%-4d %8llu |     %6.3f %6.3f %6.3f      |     %6.3f %6.3f %6.3f      | %9.2f %9.2f\n",
        width, height, static_cast<unsigned long long>(pooled.frames()), others.acc, others.tpr,
        others.fpr, safe.acc, safe.tpr, safe.fpr, at(0.5), at(0.99));
    std::fflush(stdout);
    if (json != nullptr) {
      std::fprintf(json,
                   "%s{\"width\":%d,\"height\":%d,\"frames\":%llu,\"cost50_ms\":%.4f,"
                   "\"cost99_ms\":%.4f,",
                   first ? "" : ",", width, height,
                   static_cast<unsigned long long>(pooled.frames()), at(0.5), at(0.99));
      json_rates(json, "danger_vs_others", others);
      std::fprintf(json, ",");
      json_rates(json, "danger_vs_safe", safe);
      std::fprintf(json, "}");
    }
    first = false;
  }
  if (json != nullptr) {
    std::fprintf(json, "]}\n");
    if (json != stdout) {
      std::fclose(json);
    }
  }
  return 0;
}

int run_eval(const Config& config, const EvalRequest& request) {
  apply_process_settings(config);
  for (const std::string& pair : request.pairs) {
    if (const int status = score_pair(config, pair); status != 0) {
      return status;
    }
  }
  const auto groups = scene_groups(request.sequences, request.groups);
  if (groups.empty()) {
    return 0;
  }
  if (!request.resolutions.empty()) {
    return run_resolution_study(config, request, groups);
  }
  // Each recording is run once, however many groups hold it.
  std::map<std::string, SceneResult> scenes;
  std::vector<std::string> order;
  for (const auto& [name, dirs] : groups) {
    for (const std::string& dir : dirs) {
      if (scenes.find(dir) == scenes.end()) {
        scenes.emplace(dir, evaluate(config, dir));
        order.push_back(dir);
      }
    }
  }
  std::printf("stepguard eval at %dx%d: %zu scenes in %zu groups\n", config.rectifier.width_px,
              config.rectifier.height_px, scenes.size(), groups.size());
  for (const std::string& dir : order) {
    print_scene(scenes.at(dir));
  }
  std::vector<ConfusionMatrix> pooled;
  for (const auto& [name, dirs] : groups) {
    std::vector<const SceneResult*> members;
    for (const std::string& dir : dirs) {
      members.push_back(&scenes.at(dir));
    }
    pooled.push_back(print_group(name, members));
  }

  if (!request.json_path.empty()) {
    std::FILE* out = request.json_path == "-" ? stdout : std::fopen(request.json_path.c_str(), "w");
    if (out == nullptr) {
      std::fprintf(stderr, "stepguard eval: --json %s: cannot open for writing\n",
                   request.json_path.c_str());
      return 2;
    }
    std::fprintf(out, "{\"width\":%d,\"height\":%d,\"scenes\":[", config.rectifier.width_px,
                 config.rectifier.height_px);
    for (std::size_t i = 0; i < order.size(); ++i) {
      std::fprintf(out, "%s", i ? "," : "");
      json_scene(out, scenes.at(order[i]));
    }
    std::fprintf(out, "],\"groups\":[");
    for (std::size_t g = 0; g < groups.size(); ++g) {
      std::fprintf(out, "%s{\"name\":\"%s\",\"frames\":%llu,", g ? "," : "",
                   groups[g].first.c_str(), static_cast<unsigned long long>(pooled[g].frames()));
      json_rates(out, "danger_vs_others", rates_of(pooled[g].danger_vs_others()));
      std::fprintf(out, ",");
      json_rates(out, "danger_vs_safe", rates_of(pooled[g].danger_vs_safe()));
      std::fprintf(out, "}");
    }
    std::fprintf(out, "]}\n");
    if (out != stdout) {
      std::fclose(out);
    }
  }
  return 0;
}

}  // namespace stepguard
