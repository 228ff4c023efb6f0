#pragma once

#include <string>
#include <vector>

#include "config/config.h"
#include "pipeline/evaluation/classification_metrics.h"

namespace stepguard {

// What `stepguard eval` scores.
struct EvalRequest {
  std::vector<std::string> sequences;  // labelled recordings (labels.csv beside mav0/)
  // Rectified pairs with ground truth, "LEFT,RIGHT,GROUND_TRUTH,SCALE" (ground truth
  // disparity = pixel value / SCALE, 0 = unknown), e.g. the Middlebury sets.
  std::vector<std::string> pairs;
  // Groups of scenes, "NAME=DIR[,DIR...]" (the paper's G1..G5): figures are given per group,
  // with the standard error over the group's scenes. Loose recordings form the group "all".
  std::vector<std::string> groups;
  // "WxH" working resolutions: run the resolution study (one row per resolution) instead
  // of the evaluation at the configured resolution, or before it with report_dir.
  std::vector<std::string> resolutions;
  // Impaired walks, "AXIS/SEVERITY[/LABEL]=DIR[,DIR...]": the robustness matrix, one row
  // per impairment and one column per severity, at each of matrix_resolutions ("WxH";
  // none: the configured resolution).
  std::vector<std::string> impaired;
  std::vector<std::string> matrix_resolutions;
  std::string json_path;  // machine-readable results; empty = none
  // Folder each --pair's disparity is written to, as a 16-bit PNG of disparity x 256 (the
  // scene generator's ground-truth format), 0 where the matcher found none; empty = none.
  std::string write_disparity_dir;
  // Folder for the HTML report (index.html); empty = none. With resolutions, the report
  // holds both the study and the evaluation at the configured resolution.
  std::string report_dir;
  std::string command;  // the command line, shown on the report
};

// Runs the drop-off pipeline over each labelled recording and prints, per scene and
// overall, the 3-class confusion matrix and, for danger against the others and danger
// against safe, the paper's ACC, TPR, FPR, FNR, TNR and PPV, with the standard error over
// scenes; where a recording has ground-truth disparity, also the matcher's Middlebury-style
// scores. Returns the exit status.
int run_eval(const Config& config, const EvalRequest& request);

// Prints, for danger against the others and against safe, each measure's mean and
// standard error over scenes (the paper's error bars).
void print_spread_over_scenes(const std::vector<const ConfusionMatrix*>& scenes);

// Named groups of recordings: loose ones first as "all", then each "NAME=DIR[,DIR...]";
// throws std::invalid_argument for a malformed group.
std::vector<std::pair<std::string, std::vector<std::string>>> scene_groups(
    const std::vector<std::string>& loose, const std::vector<std::string>& specs);

}  // namespace stepguard
