#include "pipeline/evaluation/threshold_training.h"

#include <cmath>

namespace stepguard {

namespace {

double score(const BinaryCounts& c, TrainingCriterion criterion) {
  const BinaryRates r = rates_of(c);
  const auto zero_if_nan = [](double v) { return std::isnan(v) ? 0.0 : v; };
  if (criterion == TrainingCriterion::kBalancedAccuracy) {
    const double tpr = std::isnan(r.tpr) ? zero_if_nan(r.tnr) : r.tpr;
    const double tnr = std::isnan(r.tnr) ? tpr : r.tnr;
    return (tpr + tnr) / 2.0;
  }
  return zero_if_nan(r.acc);
}

// Searches one band's thresholds for a binary target.
BandThresholds search_band(std::span<const TrainingScene* const> scenes, bool lower_band,
                           const TrainingParams& params, double* best_score) {
  std::vector<BandThresholds> best;
  *best_score = -1.0;
  for (const double margin : params.margins_m) {
    for (const double ratio : params.ratios) {
      const BandThresholds candidate{margin, ratio};
      BinaryCounts counts;
      for (const TrainingScene* scene : scenes) {
        for (const TrainingFrame& f : scene->frames) {
          const bool target =
              lower_band ? f.label == DropOffState::kDanger : f.label != DropOffState::kSafe;
          const bool positive = band_positive(lower_band ? f.lower : f.upper, candidate, params);
          counts.tp += target && positive;
          counts.fn += target && !positive;
          counts.fp += !target && positive;
          counts.tn += !target && !positive;
        }
      }
      const double s = score(counts, params.criterion);
      if (s > *best_score + 1e-12) {
        *best_score = s;
        best.clear();
      }
      if (std::abs(s - *best_score) <= 1e-12) {
        best.push_back(candidate);
      }
    }
  }
  // Of equally good candidates take the middle one (margin first, then ratio): on data that
  // separate cleanly it stays clear of both the floor's noise and the smallest drop.
  return best.empty() ? BandThresholds{} : best[best.size() / 2];
}

}  // namespace

TrainingParams default_training_params(double camera_height_m, double bin_m,
                                       double min_valid_share) {
  TrainingParams p;
  p.camera_height_m = camera_height_m;
  p.bin_m = bin_m;
  p.min_valid_share = min_valid_share;
  for (int k = 0; k * bin_m <= 0.30 + 1e-9; ++k) {
    p.margins_m.push_back(k * bin_m);
  }
  p.ratios = {0.005, 0.01, 0.02, 0.03, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3, 0.4};
  return p;
}

bool band_readable(const HeightHistogram& band, const TrainingParams& params) {
  return band.valid > 0 && band.pixels > 0 &&
         static_cast<double>(band.valid) / band.pixels >= params.min_valid_share;
}

bool band_positive(const HeightHistogram& band, const BandThresholds& t,
                   const TrainingParams& params) {
  const auto n =
      static_cast<double>(pixels_below(band, params.camera_height_m + t.margin_m, params.bin_m));
  return (band_readable(band, params) && n / band.valid > t.ratio) ||
         (band.pixels > 0 && n / band.pixels > t.ratio);
}

DropOffState predict(const TrainingFrame& frame, const Thresholds& t,
                     const TrainingParams& params) {
  return predict(band_positive(frame.lower, t.lower, params), band_readable(frame.lower, params),
                 band_positive(frame.upper, t.upper, params), band_readable(frame.upper, params));
}

Thresholds train_thresholds(std::span<const TrainingScene* const> scenes,
                            const TrainingParams& params) {
  Thresholds t;
  t.lower = search_band(scenes, true, params, &t.lower_score);
  t.upper = search_band(scenes, false, params, &t.upper_score);
  return t;
}

std::vector<Fold> leave_one_scene_out(const std::vector<TrainingScene>& scenes,
                                      const TrainingParams& params) {
  std::vector<Fold> folds;
  for (std::size_t held = 0; held < scenes.size(); ++held) {
    Fold fold;
    fold.held_out = scenes[held].name;
    std::vector<const TrainingScene*> training;
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      if (i != held) {
        training.push_back(&scenes[i]);
        fold.trained_on.push_back(scenes[i].name);
      }
    }
    fold.thresholds = train_thresholds(training, params);
    for (const TrainingFrame& f : scenes[held].frames) {
      fold.held_out_result.add(f.label, predict(f, fold.thresholds, params));
    }
    folds.push_back(std::move(fold));
  }
  return folds;
}

}  // namespace stepguard
