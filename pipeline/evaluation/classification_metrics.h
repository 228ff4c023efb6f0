#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/hazards/hazard_report.h"

namespace stepguard {

// Counts of one binary problem (positive = danger).
struct BinaryCounts {
  std::uint64_t tp = 0, fp = 0, tn = 0, fn = 0;

  std::uint64_t total() const { return tp + fp + tn + fn; }
};

// The paper's measures of a binary problem (descending-stairs-low-power-stereo.txt,
// section 5.1): recognition rate (accuracy), recall (TPR), false positive rate, missed rate
// (FNR = 1 - TPR), true negative rate and precision (PPV). A rate whose denominator is
// zero is NaN: "no such frames", not 0 or 1.
struct BinaryRates {
  double acc = 0.0, tpr = 0.0, fpr = 0.0, fnr = 0.0, tnr = 0.0, ppv = 0.0;
};

BinaryRates rates_of(const BinaryCounts& counts);

// F_beta (accessible-section-detection.txt, eq. 4): (1 + b^2) P R / (b^2 P + R); b = 0.5
// weighs precision over recall. NaN without positives predicted or present.
double f_beta(const BinaryCounts& counts, double beta);

// Counts of two masks of the same size, pixel by pixel (non-zero: positive).
BinaryCounts mask_counts(const cv::Mat& truth, const cv::Mat& predicted);

// Labels (safe, warning, danger) against predictions (unknown, safe, warning, danger) of a
// set of frames.
class ConfusionMatrix {
 public:
  void add(DropOffState label, DropOffState predicted);
  void add(const ConfusionMatrix& other);

  // Frames labelled `label` (kSafe, kWarning or kDanger) predicted `predicted`.
  std::uint64_t count(DropOffState label, DropOffState predicted) const;
  std::uint64_t frames() const;

  // Danger against everything else: every frame counts; an unknown prediction is not danger.
  BinaryCounts danger_vs_others() const;
  // Danger against safe only: frames labelled warning are left out, as in the paper's
  // figures 15 and 16 (b).
  BinaryCounts danger_vs_safe() const;

 private:
  static std::size_t row(DropOffState label);
  std::array<std::array<std::uint64_t, 4>, 3> counts_{};  // [label][predicted]
};

// The mean of one measure over scenes and its standard error (sample standard deviation
// over sqrt(n)), as the paper's error bars; NaN scenes (no frames of the kind) are left out.
struct MeanAndError {
  double mean = 0.0;
  double standard_error = 0.0;
  int scenes = 0;
};

MeanAndError mean_and_error(const std::vector<double>& per_scene);

}  // namespace stepguard
