#include "daemon/tools/resolution_study.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "daemon/tools/eval_scene.h"
#include "daemon/tools/json_rates.h"
#include "drivers/file_io.h"

namespace stepguard {

ResolutionStudy run_resolution_study(const Config& config, const std::vector<std::string>& dirs,
                                     const std::vector<std::string>& resolutions,
                                     const std::string& json_path) {
  std::vector<std::pair<int, int>> sizes;
  for (const std::string& spec : resolutions) {
    int width = 0, height = 0;
    if (std::sscanf(spec.c_str(), "%dx%d", &width, &height) != 2 || width <= 0 || height <= 0) {
      throw std::invalid_argument("--resolution " + spec + ": expected WxH");
    }
    sizes.emplace_back(width, height);
  }
  std::unique_ptr<OutputFile> json_file;
  std::FILE* json = nullptr;
  if (!json_path.empty()) {
    json_file = std::make_unique<OutputFile>(json_path);
    json = json_file->stream();
    std::fprintf(json, "{\"resolutions\":[");
  }
  std::printf("resolution study over %zu scenes (frames pooled)\n", dirs.size());
  std::printf("%-9s %8s | %-29s | %-29s | %9s %9s\n", "size", "frames",
              "danger vs others: ACC TPR FPR", "danger vs safe: ACC TPR FPR", "cost50 ms",
              "cost99 ms");
  ResolutionStudy study;
  for (const auto& [width, height] : sizes) {
    Config c = config;
    c.rectifier.width_px = width;
    c.rectifier.height_px = height;
    ResolutionRow row;
    row.width_px = width;
    row.height_px = height;
    ReportCurveSet set{std::to_string(width) + "x" + std::to_string(height), {}};
    std::vector<double> cost;
    for (const std::string& dir : dirs) {
      SceneResult scene = evaluate_scene(c, dir, nullptr);
      row.pooled.add(scene.matrix);
      cost.insert(cost.end(), scene.cost_ms.begin(), scene.cost_ms.end());
      set.scenes.push_back(std::move(scene.frames));
    }
    std::sort(cost.begin(), cost.end());
    const auto at = [&](double q) {
      return cost.empty()
                 ? 0.0
                 : cost[std::min(cost.size() - 1,
                                 static_cast<std::size_t>(q * static_cast<double>(cost.size())))];
    };
    row.cost50_ms = at(0.5);
    row.cost99_ms = at(0.99);
    const BinaryRates others = rates_of(row.pooled.danger_vs_others());
    const BinaryRates safe = rates_of(row.pooled.danger_vs_safe());
    std::printf(
        "%4dx%-4d %8llu |     %6.3f %6.3f %6.3f      |     %6.3f %6.3f %6.3f      | %9.2f %9.2f\n",
        width, height, static_cast<unsigned long long>(row.pooled.frames()), others.acc, others.tpr,
        others.fpr, safe.acc, safe.tpr, safe.fpr, row.cost50_ms, row.cost99_ms);
    std::fflush(stdout);
    if (json != nullptr) {
      std::fprintf(json,
                   "%s{\"width\":%d,\"height\":%d,\"frames\":%llu,\"cost50_ms\":%.4f,"
                   "\"cost99_ms\":%.4f,",
                   study.rows.empty() ? "" : ",", width, height,
                   static_cast<unsigned long long>(row.pooled.frames()), row.cost50_ms,
                   row.cost99_ms);
      json_rates(json, "danger_vs_others", others);
      std::fprintf(json, ",");
      json_rates(json, "danger_vs_safe", safe);
      std::fprintf(json, "}");
    }
    study.rows.push_back(std::move(row));
    study.curve_sets.push_back(std::move(set));
  }
  if (json != nullptr) {
    std::fprintf(json, "]}\n");
    json_file->finish();
  }
  return study;
}

}  // namespace stepguard
