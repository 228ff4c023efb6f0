// The accessible section evaluated as the paper does (accessible-section-detection.txt,
// section 5.2: ROC and PR AUC over a threshold sweep, F0.5, F1 and pixel accuracy at the
// operating point) against the scene generator's ground-truth masks, through the real
// matcher and ground tracker at 320x240. Prints the paper-style table.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "pipeline/evaluation/classification_metrics.h"
#include "pipeline/evaluation/operating_curve.h"
#include "rendered_stages.h"
#include "tools/scenegen/truth_masks.h"

namespace stepguard::accessible_scene_test {
namespace {

struct SceneCase {
  std::string name;
  double tilt_deg = 20.0;
  std::vector<scenegen::Edge> edges;
  std::vector<scenegen::Box> boxes;
};

struct Scores {
  double roc_auc = 0.0, pr_auc = 0.0, f05 = 0.0, f1 = 0.0, accuracy = 0.0;
};

// Scores of a scene over the whole image, and over the part the matcher can read (its
// valid region: the left d_max columns have no match in the right image, and are never
// claimed accessible).
struct SceneScores {
  Scores image, readable;
};

Scores scores_of(const std::vector<OperatingPoint>& points) {
  Scores s;
  const CurveSummary curve = summarise_curve(points);
  s.roc_auc = curve.roc_auc;
  s.pr_auc = curve.average_precision;
  const BinaryCounts& at_one = points[10].counts;  // threshold 1: the configured tolerances
  s.f05 = f_beta(at_one, 0.5);
  s.f1 = f_beta(at_one, 1.0);
  s.accuracy = rates_of(at_one).acc;
  return s;
}

void add(BinaryCounts& to, const BinaryCounts& counts) {
  to.tp += counts.tp;
  to.fp += counts.fp;
  to.tn += counts.tn;
  to.fn += counts.fn;
}

const std::vector<double>& thresholds() {
  static const std::vector<double> t = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7,  0.8, 0.9,
                                        1.0, 1.2, 1.5, 2.0, 3.0, 5.0, 10., 100., 1e30};
  return t;
}

SceneScores evaluate(const SceneCase& c) {
  scenegen::Scene scene;
  scene.rig.tilt_deg = c.tilt_deg;
  scene.edges = c.edges;
  scene.boxes = c.boxes;
  scene.render.noise_sigma = 1.0;
  scenegen::set_resolution(scene, 320, 240);

  Config config;
  config.rectifier = {320, 240};
  config.mount.camera_height_m = scene.rig.camera_height_m;
  config.mount.tilt_deg = c.tilt_deg;
  if (c.tilt_deg < 30.0) {
    // The drop-off bands and the ground fit where a mount looking further sees the floor.
    config.dropoff.danger_distance_m = 1.6;
    config.dropoff.warning_distance_m = 2.4;
    config.ground_fit.region_distance_m = 2.4;
  }
  testing::RenderedStages rendered(scene, config);
  const scenegen::Renderer& renderer = rendered.renderer();
  const StereoStages& stages = rendered.stages();
  std::vector<OperatingPoint> points(thresholds().size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i].threshold = thresholds()[i];
  }
  std::vector<OperatingPoint> readable = points;
  const cv::Rect roi = stages.matcher().valid_roi();
  cv::Mat predicted;
  for (int i = 0; i < 6; ++i) {
    const scenegen::CameraPose pose = renderer.pose_at(0.0, 0.1 * i);
    rendered.look(pose);
    if (i < 2) {
      continue;  // the tracker settles on the floor
    }
    const cv::Mat truth = scenegen::accessible_truth(renderer, pose);
    for (std::size_t k = 0; k < points.size(); ++k) {
      stages.accessible_section()->mask(points[k].threshold, predicted);
      add(points[k].counts, mask_counts(truth, predicted));
      add(readable[k].counts, mask_counts(truth(roi), predicted(roi)));
    }
  }
  return {scores_of(points), scores_of(readable)};
}

// Mean of the finite values (a scene without a negative pixel has no ROC).
struct Mean {
  double sum[5] = {}, n[5] = {};
  void add(const Scores& s) {
    const double v[5] = {s.roc_auc, s.pr_auc, s.f05, s.f1, s.accuracy};
    for (int i = 0; i < 5; ++i) {
      if (std::isfinite(v[i])) {
        sum[i] += v[i];
        n[i] += 1.0;
      }
    }
  }
  Scores get() const {
    return {sum[0] / n[0], sum[1] / n[1], sum[2] / n[2], sum[3] / n[3], sum[4] / n[4]};
  }
};

void print_row(const char* name, const Scores& s) {
  std::printf("%-20s %6.3f %6.3f %6.3f %6.3f %6.3f", name, s.roc_auc, s.pr_auc, s.f05, s.f1,
              s.accuracy);
}

TEST(AccessibleScene, PaperMeasuresOnGeneratedScenes) {
  using scenegen::Box;
  const std::vector<SceneCase> cases = {
      {"flat floor", 20.0, {}, {}},
      {"box ahead", 20.0, {}, {{-0.3, 0.3, 2.0, 2.4, 0.8}}},
      {"narrow passage", 20.0, {}, {{-1.5, -0.35, 2.2, 2.6, 1.0}, {0.35, 1.5, 2.2, 2.6, 1.0}}},
      {"wall", 20.0, {}, {{-3.0, 3.0, 3.0, 3.2, 2.0}}},
      {"pole", 20.0, {}, {{0.2, 0.28, 1.8, 1.88, 1.5}}},
      {"curb down", 20.0, {scenegen::curb(2.5, 0.12)}, {}},
      {"stairs up", 20.0, {scenegen::stairs_up(2.5, 0.17, 0.28, 5)}, {}},
      {"seed mount, box", 38.0, {}, {{-0.2, 0.2, 1.3, 1.6, 0.5}}},
  };
  std::printf("%-20s %34s   %34s\n", "", "whole image", "where the matcher reads");
  std::printf("%-20s %6s %6s %6s %6s %6s   %6s %6s %6s %6s %6s\n", "scene", "ROC", "PR", "F0.5",
              "F1", "Acc.", "ROC", "PR", "F0.5", "F1", "Acc.");
  Mean image, readable;
  for (const SceneCase& c : cases) {
    const SceneScores s = evaluate(c);
    print_row(c.name.c_str(), s.image);
    std::printf("   %6.3f %6.3f %6.3f %6.3f %6.3f\n", s.readable.roc_auc, s.readable.pr_auc,
                s.readable.f05, s.readable.f1, s.readable.accuracy);
    image.add(s.image);
    readable.add(s.readable);
    EXPECT_GT(s.image.f05, 0.85) << c.name;
    EXPECT_GT(s.readable.f05, 0.90) << c.name;
  }
  const Scores mi = image.get(), mr = readable.get();
  print_row("mean", mi);
  std::printf("   %6.3f %6.3f %6.3f %6.3f %6.3f\n", mr.roc_auc, mr.pr_auc, mr.f05, mr.f1,
              mr.accuracy);
  print_row("paper (20 videos)", {0.852, 0.753, 0.861, 0.828, 0.784});
  std::printf("\n");
  // The paper's headline, F0.5 (precision first: an obstacle called floor is the error
  // that hurts), beaten on the whole image; where the matcher reads, every measure.
  EXPECT_GT(mi.f05, 0.861);
  EXPECT_GT(mr.f05, 0.861);
  EXPECT_GT(mr.f1, 0.828);
  EXPECT_GT(mr.accuracy, 0.784);
  EXPECT_GT(mr.roc_auc, 0.852);
  EXPECT_GT(mr.pr_auc, 0.753);
}

}  // namespace
}  // namespace stepguard::accessible_scene_test
