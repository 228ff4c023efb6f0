#include "pipeline/evaluation/threshold_training.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace stepguard::threshold_training_test {
namespace {

constexpr double kHeight = 0.78;

// A band of 1000 pixels, all valid: the floor at camera height with +-1 cm of noise, and
// `deeper` pixels `drop_m` below it.
HeightHistogram band(int deeper, double drop_m) {
  HeightHistogram h;
  h.counts.assign(400, 0);
  h.pixels = h.valid = 1000;
  for (int i = 0; i < 1000 - deeper; ++i) {
    ++h.counts[static_cast<std::size_t>(77 + i % 3)];  // 0.77, 0.78, 0.79 m
  }
  h.counts[static_cast<std::size_t>(std::lround((kHeight + drop_m) * 100))] +=
      static_cast<std::uint32_t>(deeper);
  return h;
}

// A scene approaching a drop: safe frames, then warning (the upper band sees it), then
// danger (both bands do).
TrainingScene approach(const std::string& name, double drop_m) {
  TrainingScene s;
  s.name = name;
  for (int i = 0; i < 30; ++i) {
    s.frames.push_back({DropOffState::kSafe, band(0, 0), band(0, 0)});
  }
  for (int i = 0; i < 10; ++i) {
    s.frames.push_back({DropOffState::kWarning, band(0, 0), band(300, drop_m)});
  }
  for (int i = 0; i < 20; ++i) {
    s.frames.push_back({DropOffState::kDanger, band(400, drop_m), band(1000, drop_m)});
  }
  return s;
}

TrainingParams params() {
  return default_training_params(kHeight, 0.01, 0.3);
}

TEST(ThresholdTraining, RecoversAGroundThresholdBetweenTheFloorAndTheFirstStep) {
  const std::vector<TrainingScene> scenes{approach("curb-6cm", 0.06), approach("stairs", 0.17)};
  std::vector<const TrainingScene*> all{&scenes[0], &scenes[1]};
  const Thresholds t = train_thresholds(all, params());
  // The floor's noise reaches 0.79 m, the shallowest drop starts at 0.84 m: T_Gl must lie
  // between (the paper: near the camera-to-first-step distance).
  EXPECT_GT(kHeight + t.lower.margin_m, 0.79);
  EXPECT_LE(kHeight + t.lower.margin_m, 0.84);
  EXPECT_GT(kHeight + t.upper.margin_m, 0.79);
  EXPECT_LE(kHeight + t.upper.margin_m, 0.84);
  EXPECT_DOUBLE_EQ(t.lower_score, 1.0);
  for (const TrainingScene& s : scenes) {
    for (const TrainingFrame& f : s.frames) {
      EXPECT_EQ(predict(f, t, params()), f.label);
    }
  }
}

TEST(ThresholdTraining, CrossValidationNeverTrainsOnTheHeldOutScene) {
  const std::vector<TrainingScene> scenes{approach("a", 0.06), approach("b", 0.12),
                                          approach("c", 0.17)};
  const std::vector<Fold> folds = leave_one_scene_out(scenes, params());
  ASSERT_EQ(folds.size(), 3U);
  for (const Fold& fold : folds) {
    EXPECT_EQ(std::count(fold.trained_on.begin(), fold.trained_on.end(), fold.held_out), 0);
    EXPECT_EQ(fold.trained_on.size(), 2U);
    EXPECT_EQ(fold.held_out_result.frames(), 60U);
  }
  EXPECT_EQ(folds[0].held_out, "a");
}

TEST(ThresholdTraining, AHeldOutShallowerDropShowsInTheCrossValidatedFigures) {
  // Trained only on deep stairs, the threshold may sit deeper than a 4 cm curb: the held-out
  // curb's dangers are then missed, and cross-validation must say so.
  const std::vector<TrainingScene> scenes{approach("curb-4cm", 0.04), approach("stairs-a", 0.17),
                                          approach("stairs-b", 0.18)};
  const std::vector<Fold> folds = leave_one_scene_out(scenes, params());
  const BinaryRates curb = rates_of(folds[0].held_out_result.danger_vs_others());
  const BinaryRates stairs = rates_of(folds[1].held_out_result.danger_vs_others());
  EXPECT_DOUBLE_EQ(stairs.tpr, 1.0);
  EXPECT_GT(folds[0].thresholds.lower.margin_m, 0.04);
  EXPECT_LT(curb.tpr, 0.5);
}

TEST(ThresholdTraining, SparseBandsFollowTheClassifiersRule) {
  HeightHistogram sparse = band(0, 0);
  std::fill(sparse.counts.begin(), sparse.counts.end(), 0U);
  sparse.valid = 100;       // 10% valid: unreadable
  sparse.counts[95] = 100;  // all of it far below the floor
  const TrainingParams p = params();
  EXPECT_FALSE(band_readable(sparse, p));
  EXPECT_TRUE(band_positive(sparse, BandThresholds{0.04, 0.05}, p));   // 10% of all pixels
  EXPECT_FALSE(band_positive(sparse, BandThresholds{0.04, 0.15}, p));  // not 15%
}

}  // namespace
}  // namespace stepguard::threshold_training_test
