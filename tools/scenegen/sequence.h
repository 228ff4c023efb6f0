#pragma once

#include <stdexcept>
#include <string>

#include "tools/scenegen/scene.h"

namespace stepguard::scenegen {

// The output directory or one of its files could not be written.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What write_sequence produced.
struct SequenceSummary {
  int frames = 0;        // left images (and label rows)
  int right_frames = 0;  // right images (frames minus the omitted ones)
  int safe = 0;
  int warning = 0;
  int danger = 0;
  double seconds = 0.0;  // wall time spent
};

// Renders the scene's walk into out_dir in the EuRoC/ASL layout:
// mav0/cam{0,1}/data.csv, data/<t_ns>.png and sensor.yaml, labels.csv, scene.yaml and, if
// asked, ground_truth/disparity/<t_ns>.png (16-bit, disparity * 256, 0 = none).
// Throws SceneError for a scene that cannot be rendered, OutputError for I/O failures.
SequenceSummary write_sequence(const Scene& scene, const std::string& out_dir);

// "NAME: N frames (M right), safe A, warning B, danger C -> DIR (T s)".
std::string summary_line(const Scene& scene, const SequenceSummary& summary,
                         const std::string& out_dir);

// The EuRoC sensor.yaml text of camera 0 (left) or 1 (right).
std::string sensor_yaml(const Scene& scene, int camera);

}  // namespace stepguard::scenegen
