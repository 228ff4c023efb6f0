#pragma once

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "config/config.h"
#include "pipeline/evaluation/classification_metrics.h"

namespace stepguard {

// The walks of one cell of the robustness matrix: an impairment at one severity
// (`stepguard eval --impaired AXIS/SEVERITY[/LABEL]=DIR[,DIR...]`).
struct ImpairedWalks {
  std::string axis;      // "row-offset"
  std::string severity;  // "target"
  std::string label;     // "1 px" (empty: none given)
  std::vector<std::string> dirs;
};

// Reads the --impaired specs; throws std::invalid_argument naming a malformed one or a
// folder that is not there.
std::vector<ImpairedWalks> parse_impaired(const std::vector<std::string>& specs);

// One cell's figures: its walks' frames pooled.
struct RobustnessCell {
  ImpairedWalks walks;
  ConfusionMatrix pooled;

  // Frames labelled danger that were called danger.
  double danger_recall() const;
  // Frames labelled safe that were called danger: the false alarm that makes a walker
  // switch the device off.
  double false_danger() const;
  // Frames of any label the pipeline left undecided: honest, but no help.
  double unknown() const;
};

// The matrix at one working resolution: one row per impairment, one column per severity.
struct RobustnessMatrix {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::string> axes;        // rows, in the order first given
  std::vector<std::string> severities;  // columns, likewise
  std::vector<RobustnessCell> cells;

  // The cell at (axis, severity), or nullptr where none was given.
  const RobustnessCell* cell(const std::string& axis, const std::string& severity) const;
};

// Lays the cells out as rows and columns.
RobustnessMatrix make_matrix(int width_px, int height_px, std::vector<RobustnessCell> cells);

// Runs the pipeline over every cell's walks at each working resolution ("WxH"; none: the
// configured one) and gives one matrix per resolution. Throws std::invalid_argument for a
// malformed resolution.
std::vector<RobustnessMatrix> run_robustness(const Config& config,
                                             const std::vector<ImpairedWalks>& walks,
                                             const std::vector<std::string>& resolutions);

// The matrix as a text table: per cell danger recall, false danger and unknown share.
void print_matrix(const RobustnessMatrix& matrix);

// The matrix as a JSON object (one entry per cell) on an open stream.
void json_matrix(std::FILE* out, const RobustnessMatrix& matrix);

// The report's section: one HTML table per resolution, cells that miss issue 23's bar
// (recall 0.99, false danger 1 %) marked, and those that decided almost nothing and said
// so (95 % unknown or more) marked apart.
void robustness_section(std::ostringstream& html, const std::vector<RobustnessMatrix>& matrices);

}  // namespace stepguard
