#include "tools/scenegen/labels.h"

#include <algorithm>
#include <cmath>

namespace stepguard::scenegen {

std::string_view to_string(Label label) {
  switch (label) {
    case Label::kSafe:
      return "safe";
    case Label::kWarning:
      return "warning";
    case Label::kDanger:
      return "danger";
  }
  return "safe";
}

Label classify(std::optional<double> distance_m, const LabelBands& bands) {
  if (!distance_m || *distance_m < 0.0) {
    return Label::kSafe;
  }
  if (*distance_m < bands.danger_m) {
    return Label::kDanger;
  }
  if (*distance_m < bands.warning_m) {
    return Label::kWarning;
  }
  return Label::kSafe;
}

double walk_z_at(const Walk& walk, double t_s) {
  const double free_z = walk.start_z_m + walk.speed_mps * t_s;
  if (!walk.stop_at_z_m || *walk.stop_at_z_m < walk.start_z_m || walk.speed_mps <= 0.0 ||
      free_z <= *walk.stop_at_z_m) {
    return free_z;
  }
  const double t_reach = (*walk.stop_at_z_m - walk.start_z_m) / walk.speed_mps;
  if (t_s < t_reach + walk.stand_s) {
    return *walk.stop_at_z_m;
  }
  return *walk.stop_at_z_m + walk.speed_mps * (t_s - t_reach - walk.stand_s);
}

int frame_count(const Scene& scene) {
  const long long n = std::llround(scene.walk.duration_s * scene.rig.rate_hz);
  int frames = static_cast<int>(std::max(1LL, std::min(n, 10000000LL)));
  if (scene.output.max_frames > 0 && scene.output.max_frames < frames) {
    frames = scene.output.max_frames;
  }
  return frames;
}

std::vector<FrameTruth> walk_truth(const Scene& scene, const Terrain& terrain) {
  const int frames = frame_count(scene);
  std::vector<FrameTruth> truth;
  truth.reserve(static_cast<std::size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    FrameTruth frame;
    frame.index = i;
    // Timestamps from the frame index, not by accumulating a period, so they never drift.
    frame.t_ns = kFirstTimestampNs + std::llround(i * 1e9 / scene.rig.rate_hz);
    frame.foot_x_m = scene.walk.x_m;
    frame.foot_z_m = walk_z_at(scene.walk, i / scene.rig.rate_hz);
    frame.edge_distance_m =
        terrain.nearest_drop_ahead(frame.foot_x_m, frame.foot_z_m, scene.bands.half_width_m);
    frame.label = classify(frame.edge_distance_m, scene.bands);
    truth.push_back(frame);
  }
  return truth;
}

std::vector<FrameTruth> walk_truth(const Scene& scene) {
  return walk_truth(scene, Terrain(scene.edges));
}

}  // namespace stepguard::scenegen
