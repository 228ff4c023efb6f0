#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "tools/scenegen/scene.h"
#include "tools/scenegen/terrain.h"

namespace stepguard::scenegen {

// The paper's three classes for a frame, from the distance to the nearest drop ahead.
enum class Label { kSafe, kWarning, kDanger };

std::string_view to_string(Label label);

// danger for 0 <= d < danger_m, warning for danger_m <= d < warning_m, safe beyond or
// when no descending edge lies ahead (std::nullopt).
Label classify(std::optional<double> distance_m, const LabelBands& bands);

// Where the camera's foot point is along the walk at time t_s (standing still while
// stopped, and at the end of the walk if the stop never ends).
double walk_z_at(const Walk& walk, double t_s);

// One frame of a walk: its time, where the camera's foot point is and what it should say.
struct FrameTruth {
  int index = 0;
  std::int64_t t_ns = 0;  // cam0 timestamp
  double foot_x_m = 0.0;
  double foot_z_m = 0.0;
  std::optional<double> edge_distance_m;  // nearest descending edge ahead, if any
  Label label = Label::kSafe;
};

// EuRoC-style timestamps of the synthetic sequences start here.
inline constexpr std::int64_t kFirstTimestampNs = 1600000000000000000;

// Number of frames a scene's walk produces (duration * rate, capped by max_frames).
int frame_count(const Scene& scene);

// Every frame's truth, without rendering anything.
std::vector<FrameTruth> walk_truth(const Scene& scene, const Terrain& terrain);
std::vector<FrameTruth> walk_truth(const Scene& scene);

}  // namespace stepguard::scenegen
