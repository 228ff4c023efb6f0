#pragma once

#include <string>
#include <vector>

#include "daemon/tools/robustness_matrix.h"
#include "daemon/tools/worst_frames.h"
#include "pipeline/evaluation/classification_metrics.h"
#include "pipeline/evaluation/threshold_training.h"

namespace stepguard {

// Labelled frames drawn as one line on each curve (a group, or one working resolution).
struct ReportCurveSet {
  std::string name;
  std::vector<TrainingScene> scenes;
};

// A confusion matrix under a name (a scene or a group).
struct NamedMatrix {
  std::string name;
  ConfusionMatrix matrix;
  std::size_t scenes = 1;
};

// One working resolution of the resolution study: frames pooled over its scenes.
struct ResolutionRow {
  int width_px = 0;
  int height_px = 0;
  ConfusionMatrix pooled;
  double cost50_ms = 0.0;  // per-frame match + perceive, median
  double cost99_ms = 0.0;
};

// The matcher's Middlebury-style scores on one pair or one scene with ground truth.
struct StereoRow {
  std::string name;
  int width_px = 0;
  int height_px = 0;
  double bad1 = 0.0;  // share of estimates more than 1 px off
  double bad2 = 0.0;
  double mean_abs_error_px = 0.0;
  double density = 0.0;  // share of ground-truth pixels with an estimate
};

// Everything `stepguard eval --report` puts on its page.
struct EvalReport {
  std::string command;  // how the figures were produced
  int width_px = 0;
  int height_px = 0;
  Thresholds thresholds;  // the configured ones: the operating point marked on the curves
  TrainingParams params;
  std::vector<ReportCurveSet> curve_sets;
  std::vector<NamedMatrix> groups;
  std::vector<NamedMatrix> scenes;
  std::vector<ResolutionRow> resolutions;    // empty: no resolution study was run
  std::vector<StereoRow> stereo;             // --pair sets and scenes with ground truth
  std::vector<RobustnessMatrix> robustness;  // --impaired walks, one matrix per resolution
  std::vector<WorstFrame> worst;
};

// Writes DIR/index.html, one self-contained page (inline SVG, images as data: URLs, no
// network): the measures per group, ROC and precision-recall curves with their areas and
// accuracy against T_Gl and T_Rl for the paper's two binary problems (its figures 15 and
// 16), the confusion matrices, the resolution study (figures 8-10), the matcher's scores
// against ground truth, the robustness matrix on impaired rigs and the worst frames.
// Returns the page's path; throws std::runtime_error when it cannot be written.
std::string write_report(const std::string& dir, const EvalReport& report);

// Standard base64 (RFC 4648, with padding), for data: URLs.
std::string base64(const std::vector<unsigned char>& bytes);

}  // namespace stepguard
