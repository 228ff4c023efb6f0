#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "pipeline/evaluation/classification_metrics.h"
#include "pipeline/hazards/dropoff_classifier.h"

namespace stepguard {

// One labelled frame as the threshold search sees it: the two bands' height histograms
// (Algorithm 1's, which is why the classifier keeps them) and the label.
struct TrainingFrame {
  DropOffState label = DropOffState::kSafe;
  HeightHistogram lower;
  HeightHistogram upper;
};

// The frames of one scene (one recording): the unit cross-validation leaves out.
struct TrainingScene {
  std::string name;
  std::vector<TrainingFrame> frames;
};

// One band's thresholds: T_G as a margin below the floor, and T_R.
struct BandThresholds {
  double margin_m = 0.04;
  double ratio = 0.02;
};

// The four thresholds of Algorithm 2, and how well each band's classifier did on the
// frames it was trained on.
struct Thresholds {
  BandThresholds lower;  // T_Gl, T_Rl
  BandThresholds upper;  // T_Gu, T_Ru
  double lower_score = 0.0;
  double upper_score = 0.0;
};

// What the search maximises for each band's binary classifier.
enum class TrainingCriterion : std::uint8_t {
  kAccuracy,          // the paper's: recognition rate
  kBalancedAccuracy,  // mean of TPR and TNR: not swayed by how many frames of each kind
};

// The candidates searched, and the fixed parts of the classifier.
struct TrainingParams {
  std::vector<double> margins_m;  // T_G - camera height; multiples of bin_m
  std::vector<double> ratios;     // T_R
  double camera_height_m = 0.78;
  double bin_m = 0.01;
  double min_valid_share = 0.30;
  TrainingCriterion criterion = TrainingCriterion::kAccuracy;
};

// The default grid: margins 0 to 0.30 m in bin steps, ratios from 0.5 % to 40 %.
TrainingParams default_training_params(double camera_height_m, double bin_m,
                                       double min_valid_share);

// Whether a band is positive under thresholds, by the classifier's own rule (below the
// floor in more than T_R of its valid pixels, or of all its pixels when depth is sparse).
bool band_positive(const HeightHistogram& band, const BandThresholds& t,
                   const TrainingParams& params);
bool band_readable(const HeightHistogram& band, const TrainingParams& params);

// Algorithm 2 on a training frame.
DropOffState predict(const TrainingFrame& frame, const Thresholds& t, const TrainingParams& params);

// Trains each band's classifier on its own target, as the paper does (section 4): the lower
// band on "danger", the upper band on "warning or danger" (the upper band sees the drop
// whenever it is within the warning distance), each over the whole grid.
Thresholds train_thresholds(std::span<const TrainingScene* const> scenes,
                            const TrainingParams& params);

// One fold of leave-one-scene-out cross-validation.
struct Fold {
  std::string held_out;
  std::vector<std::string> trained_on;
  Thresholds thresholds;
  ConfusionMatrix held_out_result;
};

// Leave-one-scene-out cross-validation (the paper's section 5.1, inside one group): each
// scene is held out once, thresholds are trained on the others and tested on it.
std::vector<Fold> leave_one_scene_out(const std::vector<TrainingScene>& scenes,
                                      const TrainingParams& params);

}  // namespace stepguard
