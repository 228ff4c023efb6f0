#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>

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
// asked, ground_truth/disparity/<t_ns>.png (16-bit, disparity * 256, 0 = none). With
// output.tum_rgbd the same walk is also written as a depth camera's sequence in the TUM
// RGB-D layout beside it: rgb.txt and rgb/<t>.png (the left view), depth.txt and
// depth/<t>.png (16-bit, 5000 per metre, 0 = no reading), with a Kinect's noise
// (tum_depth_image()). With output.pgm_views the views (cam0, cam1, rgb) are binary PGM
// files instead of PNG; data.csv and rgb.txt name them.
// Throws SceneError for a scene that cannot be rendered, OutputError for I/O failures.
SequenceSummary write_sequence(const Scene& scene, const std::string& out_dir);

// "NAME: N frames (M right), safe A, warning B, danger C -> DIR (T s)".
std::string summary_line(const Scene& scene, const SequenceSummary& summary,
                         const std::string& out_dir);

// The depth a Kinect-class sensor would report for the left view's ground truth (CV_32F
// disparity of the rig): Z = f B / d, measured as the structured-light disparity of a
// 580 px, 7.5 cm projector-camera pair with 1/8 px steps and a 1/16 px random error
// (Khoshelham and Elberink, Sensors 2012: the error grows with Z squared), no reading
// nearer than 0.5 m or beyond 5 m, as 16-bit TUM RGB-D units (5000 per metre).
// `seed` selects the noise, so a frame is the same on every run.
cv::Mat tum_depth_image(const cv::Mat& disparity, double focal_px, double baseline_m,
                        std::uint64_t seed);

// The EuRoC sensor.yaml text of camera 0 (left) or 1 (right).
std::string sensor_yaml(const Scene& scene, int camera);

}  // namespace stepguard::scenegen
