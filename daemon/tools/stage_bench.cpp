#include "daemon/tools/stage_bench.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <exception>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "daemon/service.h"
#include "daemon/tools/stage_budgets.h"
#include "drivers/replay_source.h"
#include "pipeline/runtime/stereo_stages.h"

namespace stepguard {

namespace {

constexpr std::size_t kWarmupFrames = 5;

const char* engine_name(MatcherEngine engine) {
  switch (engine) {
    case MatcherEngine::kGuidedBm:
      return "guided-bm";
    case MatcherEngine::kOpenCvBm:
      return "opencv-bm";
    case MatcherEngine::kOpenCvSgbm:
      return "opencv-sgbm";
  }
  return "?";
}

struct Quantiles {
  double median_ms = 0.0;
  double p99_ms = 0.0;
};

Quantiles quantiles(std::vector<double>& ms) {
  if (ms.empty()) {
    return {};
  }
  std::sort(ms.begin(), ms.end());
  const auto at = [&ms](double q) {
    const auto i = static_cast<std::size_t>(q * static_cast<double>(ms.size() - 1) + 0.5);
    return ms[std::min(i, ms.size() - 1)];
  };
  return {at(0.5), at(0.99)};
}

constexpr double budget_sum() {
  double sum = 0.0;
  for (const StageBudget& b : kStageBudgets) {
    sum += b.board_ms;
  }
  return sum;
}
static_assert(budget_sum() == kBoardFrameBudgetMs, "the stages' budgets make the frame's");

// One variant's p99 per stage, in kStageBudgets' order, and of the whole frame.
struct VariantCosts {
  int width = 0, height = 0;
  MatcherEngine engine = MatcherEngine::kGuidedBm;
  std::array<double, kStageBudgets.size()> p99_ms{};
  double total_p99_ms = 0.0;
};

VariantCosts run_variant(const Config& config, const StereoCalibration& calibration,
                         const std::vector<StereoFrame>& frames, int width, int height,
                         MatcherEngine engine) {
  Config c = config;
  c.rectifier.width_px = width;
  c.rectifier.height_px = height;
  c.matcher.engine = engine;
  StereoStages stages(pipeline_params(c, calibration));
  std::vector<double> rectify, match, ground, classify, obstacles, free_path, stairs, total;
  double searched = 0.0;
  DisparityFrame disparity;
  HazardReport report;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    stages.match(frames[i], disparity);
    stages.perceive(disparity, report);
    if (i < kWarmupFrames) {
      continue;
    }
    const double ms = 1e-6;
    rectify.push_back(static_cast<double>(disparity.rectify_ns) * ms);
    match.push_back(static_cast<double>(disparity.match_ns - disparity.rectify_ns) * ms);
    ground.push_back(static_cast<double>(report.ground_ns) * ms);
    classify.push_back(static_cast<double>(report.perceive_ns - report.ground_ns -
                                           report.obstacles_ns - report.free_path_ns -
                                           report.staircase_ns) *
                       ms);
    if (report.staircase_ns > 0) {
      stairs.push_back(static_cast<double>(report.staircase_ns) * ms);
    }
    obstacles.push_back(static_cast<double>(report.obstacles_ns) * ms);
    free_path.push_back(static_cast<double>(report.free_path_ns) * ms);
    total.push_back(static_cast<double>(disparity.match_ns + report.perceive_ns) * ms);
    searched += disparity.searched_share;
  }
  const double counted = static_cast<double>(std::max<std::size_t>(rectify.size(), 1));
  const Quantiles r = quantiles(rectify), m = quantiles(match), g = quantiles(ground),
                  k = quantiles(classify), o = quantiles(obstacles), f = quantiles(free_path),
                  s = quantiles(stairs), t = quantiles(total);
  std::printf(
      "%4dx%-4d %-11s %8.2f %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f "
      "%7.3f %7.3f %7.3f %7.3f %7.3f\n",
      width, height, engine_name(engine), searched / counted, r.median_ms, r.p99_ms, m.median_ms,
      m.p99_ms, g.median_ms, g.p99_ms, k.median_ms, k.p99_ms, o.median_ms, o.p99_ms, f.median_ms,
      f.p99_ms, s.median_ms, s.p99_ms, t.median_ms, t.p99_ms);
  std::fflush(stdout);
  return {width,
          height,
          engine,
          {r.p99_ms, m.p99_ms, g.p99_ms, k.p99_ms, o.p99_ms, f.p99_ms, s.p99_ms},
          t.p99_ms};
}

// Each stage's p99 against its budget on the board: the headroom (budget / p99 here: how
// many times slower than this machine the board may be and the stage still keep it) and,
// given the board's factor over this machine, the verdict. Returns whether all keep it.
bool print_budgets(const std::vector<VariantCosts>& variants, double board_factor) {
  std::printf("\nbudgets on the board (Cortex-A8, ms per frame the stage runs on):");
  for (const StageBudget& b : kStageBudgets) {
    std::printf(" %.*s %.0f,", static_cast<int>(b.stage.size()), b.stage.data(), b.board_ms);
  }
  std::printf(" frame %.0f\n", kBoardFrameBudgetMs);
  if (board_factor > 0.0) {
    std::printf("verdict: p99 x %.2f (the board against this machine) within budget\n",
                board_factor);
  } else {
    std::printf("no verdict: --board-factor F gives the board's slowdown against this machine\n");
  }
  std::printf("headroom (budget / p99 here)\n%-9s %-11s", "size", "engine");
  for (const StageBudget& b : kStageBudgets) {
    std::printf(" %9.*s", static_cast<int>(b.stage.size()), b.stage.data());
  }
  std::printf(" %9s  verdict\n", "frame");
  bool all_kept = true;
  for (const VariantCosts& v : variants) {
    std::printf("%4dx%-4d %-11s", v.width, v.height, engine_name(v.engine));
    std::string over;
    const auto column = [&](std::string_view stage, double budget_ms, double p99_ms) {
      if (p99_ms <= 0.0) {
        std::printf(" %9s", "-");
        return;
      }
      std::printf(" %9.1f", budget_ms / p99_ms);
      if (board_factor > 0.0 && p99_ms * board_factor > budget_ms) {
        over += over.empty() ? " over: " : ", ";
        over += stage;
      }
    };
    for (std::size_t i = 0; i < kStageBudgets.size(); ++i) {
      column(kStageBudgets[i].stage, kStageBudgets[i].board_ms, v.p99_ms[i]);
    }
    column("frame", kBoardFrameBudgetMs, v.total_p99_ms);
    all_kept = all_kept && over.empty();
    std::printf("  %s\n", board_factor <= 0.0 ? "-" : over.empty() ? "ok" : over.c_str() + 1);
  }
  return all_kept;
}

}  // namespace

int run_stage_bench(const Config& config, const StageBenchRequest& request) {
  cv::setNumThreads(1);
  const StereoCalibration calibration = calibration_for(config.source);
  std::vector<StereoFrame> frames;
  {
    ReplaySource source(config.source.path, config.recording,
                        ReplayOptions{false, false, request.frames});
    StereoFrame frame;
    while (source.read(frame)) {
      StereoFrame copy = frame;
      copy.left = frame.left.clone();
      copy.right = frame.right.clone();
      frames.push_back(std::move(copy));
    }
  }
  if (frames.size() <= kWarmupFrames) {
    std::fprintf(stderr, "stepguard bench --stages: %s: %zu frames, more than %zu needed\n",
                 config.source.path.c_str(), frames.size(), kWarmupFrames);
    return 1;
  }
  std::printf(
      "recording: %s, %zu frames in memory (the first %zu of each run not counted), "
      "one thread\n",
      config.source.path.c_str(), frames.size(), kWarmupFrames);
  std::printf("%-9s %-11s %8s %15s %15s %15s %15s %15s %15s %15s %15s\n", "size", "engine",
              "searched", "rectify ms", "match ms", "ground ms", "classify ms", "obstacles ms",
              "free path ms", "stairs ms", "total ms");
  std::printf("%-9s %-11s %8s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s\n",
              "", "", "share", "p50", "p99", "p50", "p99", "p50", "p99", "p50", "p99", "p50", "p99",
              "p50", "p99", "p50", "p99", "p50", "p99");
  int status = 0;
  std::vector<VariantCosts> variants;
  for (const auto& [width, height] : request.resolutions) {
    for (const MatcherEngine engine : request.engines) {
      try {
        variants.push_back(run_variant(config, calibration, frames, width, height, engine));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "stepguard bench --stages: %dx%d %s: %s\n", width, height,
                     engine_name(engine), e.what());
        status = 1;
      }
    }
  }
  if (!print_budgets(variants, request.board_factor)) {
    status = 1;
  }
  return status;
}

}  // namespace stepguard
