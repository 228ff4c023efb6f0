#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tools/scenegen/scene.h"

namespace stepguard::scenegen {

// Where the real photographs of the texture axis are read: the repository's
// ../shared/data (see its README.txt), relative to the working directory.
inline constexpr const char* kSharedDataDir = "../shared/data";

// One level of an impairment: what it is called in the robustness matrix ("1.0 px") and
// how it changes a scene (at the scene's own resolution, so the label holds there). apply
// takes the shared data folder the real photographs are read from.
struct ImpairmentLevel {
  std::string severity;  // "mild", "target" (issue 23's done-when level) or "severe"
  std::string label;
  std::function<void(Scene&, const std::string& shared_data_dir)> apply;
};

// One row of the robustness matrix: a way a real rig departs from the ideal one, at rising
// severities. Declared once here; `stepguard-scenegen --impair` renders it and
// scripts/robustness walks the whole table.
struct ImpairmentAxis {
  std::string name;  // "row-offset"
  std::string description;
  std::vector<ImpairmentLevel> levels;
};

// The severities, in the matrix's column order.
std::vector<std::string> impairment_severities();

// Every axis, in the matrix's row order; the last, "combined", holds the done-when levels
// of several at once.
const std::vector<ImpairmentAxis>& impairment_axes();

// Applies "AXIS=SEVERITY" (e.g. "row-offset=target") to the scene; throws SceneError
// naming the known axes or severities when one is unknown.
void apply_impairment(Scene& scene, const std::string& spec,
                      const std::string& shared_data_dir = kSharedDataDir);

}  // namespace stepguard::scenegen
