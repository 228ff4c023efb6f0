#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "config/config.h"
#include "daemon/tools/worst_frames.h"
#include "pipeline/evaluation/classification_metrics.h"
#include "pipeline/evaluation/disparity_metrics.h"
#include "pipeline/evaluation/threshold_training.h"

namespace stepguard {

// Sums of disparity scores over frames, weighted by their pixels.
struct StereoTotals {
  std::uint64_t frames = 0, ground_truth = 0, estimated = 0;
  double bad1 = 0.0, bad2 = 0.0, error = 0.0;  // counts (rate x estimated pixels)

  void add(const DisparityScore& s);
  double per_estimate(double v) const {
    return estimated ? v / static_cast<double>(estimated) : std::nan("");
  }
  double density() const {
    return ground_truth ? static_cast<double>(estimated) / static_cast<double>(ground_truth)
                        : std::nan("");
  }
};

// What one labelled recording scored.
struct SceneResult {
  std::string name;
  ConfusionMatrix matrix;
  StereoTotals stereo;
  std::vector<double> cost_ms;  // match + perceive, per labelled frame
  TrainingScene frames;         // each labelled frame's band histograms, for the curves
  // Labelled frames whose decision predict() on the histograms does not reproduce: the
  // curves would then not describe the classifier (0 is expected).
  std::uint64_t curve_mismatches = 0;
};

// Runs the pipeline over one labelled recording at config's working resolution; offers each
// frame to `worst` when given.
SceneResult evaluate_scene(const Config& config, const std::string& dir, WorstFrames* worst);

// The configured thresholds of Algorithm 2, and the classifier's fixed parts, as the
// threshold search and the curves take them.
Thresholds configured_thresholds(const Config& config);
TrainingParams curve_params(const Config& config);

}  // namespace stepguard
