#pragma once

#include <span>
#include <vector>

#include "pipeline/evaluation/classification_metrics.h"
#include "pipeline/evaluation/threshold_training.h"

namespace stepguard {

// One operating point of a binary classifier: its counts with one threshold at `threshold`.
struct OperatingPoint {
  double threshold = 0.0;
  BinaryCounts counts;
};

// The ROC and precision-recall summaries of a set of operating points.
struct CurveSummary {
  double roc_auc = 0.0;            // area under (FPR, TPR), trapezoids, from (0,0) to (1,1)
  double average_precision = 0.0;  // sum over recall steps of precision (step interpolation)
};

// Summarises operating points of one classifier as one threshold moves. The ROC is closed
// at (0,0) (nothing positive) and (1,1) (everything positive), as a score sweep's is; a
// point without positives or negatives gives NaN. Average precision follows the points in
// order of recall, each recall step weighted by the best precision reached at that recall
// or beyond (the usual interpolated AP, e.g. PASCAL VOC's).
CurveSummary summarise_curve(std::span<const OperatingPoint> points);

// The paper's two binary problems (section 5.3, figures 15 and 16): a frame decided
// danger against every other frame, or against safe frames only (warning frames left out).
enum class BinaryProblem : std::uint8_t {
  kDangerVsOthers,
  kDangerVsSafe,
};

// Operating points of Algorithm 2 on labelled frames as the lower band's T_Rl takes each
// of `ratios` (the other thresholds as in `base`). The decision is predict(), so the point
// at the configured thresholds is the evaluation's own count.
std::vector<OperatingPoint> sweep_ratio(std::span<const TrainingScene> scenes,
                                        const Thresholds& base, const TrainingParams& params,
                                        BinaryProblem problem, std::span<const double> ratios);

// The same as the lower band's T_Gl margin below the floor takes each of `margins_m`.
std::vector<OperatingPoint> sweep_margin(std::span<const TrainingScene> scenes,
                                         const Thresholds& base, const TrainingParams& params,
                                         BinaryProblem problem, std::span<const double> margins_m);

// Ratios for a ROC sweep: -1 (every band with pixels is positive), 0, geometric steps from
// 1e-4 to 1, then just above 1 (no band is ever positive): the whole curve, end to end.
std::vector<double> roc_ratio_grid(int steps);

}  // namespace stepguard
