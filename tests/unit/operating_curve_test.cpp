#include "pipeline/evaluation/operating_curve.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

namespace stepguard::operating_curve_test {
namespace {

constexpr double kHeight = 0.78;

BinaryCounts counts(std::uint64_t tp, std::uint64_t fp, std::uint64_t positives,
                    std::uint64_t negatives) {
  return {tp, fp, negatives - fp, positives - tp};
}

TEST(OperatingCurve, SummariesMatchAHandComputation) {
  // 4 positives, 4 negatives; ROC (0,0) (0.25,0.5) (0.5,0.75) (1,1).
  const std::vector<OperatingPoint> points{{0.3, counts(0, 0, 4, 4)},
                                           {0.2, counts(2, 1, 4, 4)},
                                           {0.1, counts(3, 2, 4, 4)},
                                           {0.0, counts(4, 4, 4, 4)}};
  const CurveSummary s = summarise_curve(points);
  EXPECT_NEAR(s.roc_auc, 0.25 * 0.25 + 0.25 * 0.625 + 0.5 * 0.875, 1e-12);
  // Precision 2/3, 3/5, 1/2 at recall 0.5, 0.75, 1.
  EXPECT_NEAR(s.average_precision, 0.5 * 2.0 / 3.0 + 0.25 * 0.6 + 0.25 * 0.5, 1e-12);
}

TEST(OperatingCurve, InterpolatedPrecisionTakesTheBestAtOrBeyondARecall) {
  // Precision rises from 0.5 at recall 0.5 to 0.8 at recall 1: both steps count 0.8.
  const std::vector<OperatingPoint> points{{0.2, counts(2, 2, 4, 8)}, {0.1, counts(4, 1, 4, 8)}};
  EXPECT_NEAR(summarise_curve(points).average_precision, 0.8, 1e-12);
}

TEST(OperatingCurve, IsUndefinedWithoutBothKindsOfFrame) {
  const std::vector<OperatingPoint> points{{0.1, counts(3, 0, 4, 0)}};
  EXPECT_TRUE(std::isnan(summarise_curve(points).roc_auc));
}

// A lower band of 100 valid pixels, `deeper` of them 20 cm below the floor; the upper band
// is plain floor.
TrainingFrame frame(DropOffState label, int deeper) {
  TrainingFrame f;
  f.label = label;
  for (HeightHistogram* h : {&f.lower, &f.upper}) {
    h->counts.assign(200, 0);
    h->pixels = h->valid = 100;
    h->counts[78] = 100;
  }
  f.lower.counts[78] = static_cast<std::uint32_t>(100 - deeper);
  f.lower.counts[98] = static_cast<std::uint32_t>(deeper);
  return f;
}

TEST(OperatingCurve, RatioSweepAreaEqualsTheMannWhitneyStatistic) {
  // Danger frames mostly show more deep pixels than the others, with overlap and ties. A
  // sweep of T_Rl through every score is the score's ROC, whose area is the probability
  // that a danger frame outscores another frame (ties count half), computed here directly.
  std::mt19937 rng(7);
  std::vector<TrainingScene> scenes(2);
  std::vector<int> danger_scores, other_scores;
  std::set<double> ratios{-1.0};
  for (int i = 0; i < 300; ++i) {
    const bool danger = i % 3 == 0;
    const int deeper = std::uniform_int_distribution<int>(danger ? 5 : 0, danger ? 40 : 20)(rng);
    scenes[static_cast<std::size_t>(i % 2)].frames.push_back(
        frame(danger ? DropOffState::kDanger
                     : (i % 3 == 1 ? DropOffState::kSafe : DropOffState::kWarning),
              deeper));
    (danger ? danger_scores : other_scores).push_back(deeper);
    ratios.insert(deeper / 100.0 - 1e-9);
  }
  double wins = 0.0;
  for (const int d : danger_scores) {
    for (const int o : other_scores) {
      wins += d > o ? 1.0 : d == o ? 0.5 : 0.0;
    }
  }
  const double mann_whitney =
      wins / static_cast<double>(danger_scores.size() * other_scores.size());

  const TrainingParams params = default_training_params(kHeight, 0.01, 0.3);
  const std::vector<double> grid(ratios.begin(), ratios.end());
  const auto points =
      sweep_ratio(scenes, Thresholds{}, params, BinaryProblem::kDangerVsOthers, grid);
  ASSERT_EQ(points.size(), grid.size());
  EXPECT_NEAR(summarise_curve(points).roc_auc, mann_whitney, 1e-9);
  EXPECT_GT(mann_whitney, 0.7);
  EXPECT_LT(mann_whitney, 0.99);
  // T_Rl = -1: every frame is danger.
  EXPECT_EQ(points.front().counts.tp + points.front().counts.fp, 300u);

  // Danger against safe leaves the warning frames out.
  const auto vs_safe =
      sweep_ratio(scenes, Thresholds{}, params, BinaryProblem::kDangerVsSafe, grid);
  EXPECT_EQ(vs_safe.front().counts.total(), 200u);
  EXPECT_EQ(vs_safe.front().counts.tp, points.front().counts.tp);
}

TEST(OperatingCurve, SweepAtTheBaseThresholdsIsTheClassifiersOwnDecision) {
  std::vector<TrainingScene> scenes(1);
  ConfusionMatrix direct;
  const TrainingParams params = default_training_params(kHeight, 0.01, 0.3);
  const Thresholds base;  // T_Rl 0.02, margin 0.04
  for (int deeper = 0; deeper <= 10; ++deeper) {
    const TrainingFrame f =
        frame(deeper >= 3 ? DropOffState::kDanger : DropOffState::kSafe, deeper);
    scenes[0].frames.push_back(f);
    direct.add(f.label, predict(f, base, params));
  }
  const double ratio[] = {base.lower.ratio};
  const auto points = sweep_ratio(scenes, base, params, BinaryProblem::kDangerVsOthers, ratio);
  const BinaryCounts expected = direct.danger_vs_others();
  EXPECT_EQ(points[0].counts.tp, expected.tp);
  EXPECT_EQ(points[0].counts.fp, expected.fp);
  EXPECT_EQ(points[0].counts.fn, expected.fn);
  EXPECT_EQ(points[0].counts.tn, expected.tn);
  // 2 % is exceeded from 3 deep pixels on.
  EXPECT_EQ(points[0].counts.tp, 8u);
  EXPECT_EQ(points[0].counts.fp, 0u);

  // Moving the margin past the 20 cm drop loses every detection.
  const double margins[] = {0.0, 0.10, 0.25};
  const auto by_margin =
      sweep_margin(scenes, base, params, BinaryProblem::kDangerVsOthers, margins);
  EXPECT_EQ(by_margin[0].counts.tp, 8u);
  EXPECT_EQ(by_margin[1].counts.tp, 8u);
  EXPECT_EQ(by_margin[2].counts.tp, 0u);
}

TEST(OperatingCurve, RatioGridRunsFromEverythingToNothing) {
  const auto grid = roc_ratio_grid(40);
  EXPECT_TRUE(std::is_sorted(grid.begin(), grid.end()));
  EXPECT_LT(grid.front(), 0.0);
  EXPECT_GT(grid.back(), 1.0);
  EXPECT_EQ(grid.size(), 44u);
}

}  // namespace
}  // namespace stepguard::operating_curve_test
