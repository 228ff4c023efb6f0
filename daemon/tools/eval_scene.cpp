#include "daemon/tools/eval_scene.h"

#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "daemon/tools/labelled_replay.h"
#include "drivers/image_files.h"
#include "drivers/recording_error.h"

namespace stepguard {

namespace {

namespace fs = std::filesystem;

// Ground-truth disparity of one frame (16-bit PNG, disparity x 256, 0 = none) at the
// working resolution: nearest-neighbour reduction, disparities scaled with the width.
cv::Mat ground_truth_at(const fs::path& file, const cv::Size& working) {
  std::string error;
  const cv::Mat raw = read_grey_image(file.string(), GreyDepth::kAsStored, error);
  if (raw.empty() || raw.type() != CV_16UC1) {
    throw RecordingError(file.string() + ": not a 16-bit ground-truth disparity PNG" +
                         (error.empty() ? "" : " (" + error + ")"));
  }
  cv::Mat gt;
  raw.convertTo(gt, CV_32F, 1.0 / 256.0 * working.width / raw.cols);
  if (gt.size() != working) {
    cv::resize(gt, gt, working, 0, 0, cv::INTER_NEAREST);
  }
  return gt;
}

}  // namespace

void StereoTotals::add(const DisparityScore& s) {
  ++frames;
  ground_truth += s.ground_truth_pixels;
  estimated += s.estimated_pixels;
  const auto n = static_cast<double>(s.estimated_pixels);
  bad1 += s.bad1 * n;
  bad2 += s.bad2 * n;
  error += s.mean_abs_error_px * n;
}

Thresholds configured_thresholds(const Config& config) {
  Thresholds t;
  t.lower = {config.dropoff.t_gl_margin_m, config.dropoff.t_rl};
  t.upper = {config.dropoff.t_gu_margin_m, config.dropoff.t_ru};
  return t;
}

TrainingParams curve_params(const Config& config) {
  return default_training_params(config.mount.camera_height_m, config.dropoff.histogram_bin_m,
                                 config.dropoff.min_valid_share);
}

SceneResult evaluate_scene(const Config& config, const std::string& dir, WorstFrames* worst) {
  SceneResult scene;
  const fs::path gt_dir = fs::path(dir) / "ground_truth" / "disparity";
  const bool has_gt = fs::is_directory(gt_dir);
  const Thresholds thresholds = configured_thresholds(config);
  const TrainingParams params = curve_params(config);
  cv::Mat roi_mask;
  const std::string name = scene_name(dir);
  scene.name = replay_labelled(config, dir, [&](const LabelledFrame& f) {
    if (f.labelled) {
      const DropOffState decided = f.report.dropoff.state;
      scene.matrix.add(f.label, decided);
      scene.cost_ms.push_back(static_cast<double>(f.report.match_ns + f.report.perceive_ns) / 1e6);
      TrainingFrame frame{f.label, f.stages.classifier().lower_histogram(),
                          f.stages.classifier().upper_histogram()};
      scene.curve_mismatches += predict(frame, thresholds, params) != decided;
      scene.frames.frames.push_back(std::move(frame));
      if (worst != nullptr) {
        worst->offer(name, f);
      }
    }
    const fs::path gt_file = gt_dir / (std::to_string(f.frame.t_ns) + ".png");
    if (has_gt && fs::exists(gt_file)) {
      if (roi_mask.empty()) {
        roi_mask = cv::Mat::zeros(f.stages.geometry().size, CV_8UC1);
        roi_mask(f.stages.matcher().valid_roi()).setTo(255);
      }
      // Scored where matching is possible at all (right of StereoBM's left margin).
      scene.stereo.add(
          score_disparity(f.disparity.disparity16, f.stages.matcher().range().min_disparity_px * 16,
                          ground_truth_at(gt_file, f.stages.geometry().size), roi_mask));
    }
  });
  scene.frames.name = scene.name;
  return scene;
}

}  // namespace stepguard
