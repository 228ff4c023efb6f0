#include "pipeline/evaluation/operating_curve.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stepguard {

namespace {

BinaryCounts score(std::span<const TrainingScene> scenes, const Thresholds& t,
                   const TrainingParams& params, BinaryProblem problem) {
  BinaryCounts c;
  for (const TrainingScene& scene : scenes) {
    for (const TrainingFrame& f : scene.frames) {
      if (problem == BinaryProblem::kDangerVsSafe && f.label == DropOffState::kWarning) {
        continue;
      }
      const bool target = f.label == DropOffState::kDanger;
      const bool positive = predict(f, t, params) == DropOffState::kDanger;
      c.tp += target && positive;
      c.fn += target && !positive;
      c.fp += !target && positive;
      c.tn += !target && !positive;
    }
  }
  return c;
}

// The lower band's threshold `swept` at each of `values`, the others as in `base`.
std::vector<OperatingPoint> sweep(std::span<const TrainingScene> scenes, const Thresholds& base,
                                  const TrainingParams& params, BinaryProblem problem,
                                  std::span<const double> values, double BandThresholds::*swept) {
  std::vector<OperatingPoint> points;
  for (const double value : values) {
    Thresholds t = base;
    t.lower.*swept = value;
    points.push_back({value, score(scenes, t, params, problem)});
  }
  return points;
}

}  // namespace

CurveSummary summarise_curve(std::span<const OperatingPoint> points) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  struct Rates {
    double fpr, tpr, ppv;
  };
  std::vector<Rates> rates;
  bool has_positives = false, has_negatives = false;
  for (const OperatingPoint& p : points) {
    const BinaryRates r = rates_of(p.counts);
    has_positives = has_positives || p.counts.tp + p.counts.fn > 0;
    has_negatives = has_negatives || p.counts.fp + p.counts.tn > 0;
    rates.push_back({r.fpr, r.tpr, r.ppv});
  }
  if (!has_positives || !has_negatives) {
    return {kNaN, kNaN};
  }
  CurveSummary s;
  std::vector<Rates> roc = rates;
  roc.push_back({0.0, 0.0, kNaN});
  roc.push_back({1.0, 1.0, kNaN});
  std::sort(roc.begin(), roc.end(), [](const Rates& a, const Rates& b) {
    return a.fpr < b.fpr || (a.fpr == b.fpr && a.tpr < b.tpr);
  });
  for (std::size_t i = 1; i < roc.size(); ++i) {
    s.roc_auc += (roc[i].fpr - roc[i - 1].fpr) * (roc[i].tpr + roc[i - 1].tpr) / 2.0;
  }
  // Precision at each recall: the best precision at that recall or beyond.
  std::vector<Rates> pr;
  for (const Rates& r : rates) {
    if (!std::isnan(r.ppv)) {
      pr.push_back(r);
    }
  }
  std::sort(pr.begin(), pr.end(), [](const Rates& a, const Rates& b) { return a.tpr < b.tpr; });
  double best = 0.0;
  for (auto it = pr.rbegin(); it != pr.rend(); ++it) {
    best = std::max(best, it->ppv);
    it->ppv = best;
  }
  double recall = 0.0;
  for (const Rates& r : pr) {
    s.average_precision += (r.tpr - recall) * r.ppv;
    recall = r.tpr;
  }
  return s;
}

std::vector<OperatingPoint> sweep_ratio(std::span<const TrainingScene> scenes,
                                        const Thresholds& base, const TrainingParams& params,
                                        BinaryProblem problem, std::span<const double> ratios) {
  return sweep(scenes, base, params, problem, ratios, &BandThresholds::ratio);
}

std::vector<OperatingPoint> sweep_margin(std::span<const TrainingScene> scenes,
                                         const Thresholds& base, const TrainingParams& params,
                                         BinaryProblem problem, std::span<const double> margins_m) {
  return sweep(scenes, base, params, problem, margins_m, &BandThresholds::margin_m);
}

std::vector<double> roc_ratio_grid(int steps) {
  std::vector<double> grid{-1.0, 0.0};
  for (int i = 0; i <= steps; ++i) {
    grid.push_back(1e-4 * std::pow(1e4, static_cast<double>(i) / steps));
  }
  grid.push_back(1.0 + 1e-9);
  return grid;
}

}  // namespace stepguard
