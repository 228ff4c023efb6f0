#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/evaluation/classification_metrics.h"
#include "pipeline/evaluation/disparity_metrics.h"
#include "support/test_paths.h"

namespace stepguard::metrics_test {
namespace {

constexpr auto U = DropOffState::kUnknown;
constexpr auto S = DropOffState::kSafe;
constexpr auto W = DropOffState::kWarning;
constexpr auto D = DropOffState::kDanger;

// A hand-made confusion matrix: rows are labels, columns predictions (U, S, W, D).
//   safe:    1  50   4   5
//   warning: 0   6  10   4
//   danger:  2   3   5  30
ConfusionMatrix hand_matrix() {
  ConfusionMatrix m;
  const int table[3][4] = {{1, 50, 4, 5}, {0, 6, 10, 4}, {2, 3, 5, 30}};
  const DropOffState labels[3] = {S, W, D};
  const DropOffState predictions[4] = {U, S, W, D};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      for (int n = 0; n < table[i][j]; ++n) {
        m.add(labels[i], predictions[j]);
      }
    }
  }
  return m;
}

TEST(ClassificationMetrics, DangerVersusSafeLeavesWarningsOut) {
  const BinaryCounts b = hand_matrix().danger_vs_safe();
  EXPECT_EQ(b.tp, 30U);
  EXPECT_EQ(b.fn, 10U);  // 2 unknown + 3 safe + 5 warning: all missed dangers
  EXPECT_EQ(b.fp, 5U);
  EXPECT_EQ(b.tn, 55U);
  const BinaryRates r = rates_of(b);
  EXPECT_DOUBLE_EQ(r.tpr, 0.75);
  EXPECT_DOUBLE_EQ(r.fnr, 0.25);
  EXPECT_DOUBLE_EQ(r.fpr, 5.0 / 60.0);
  EXPECT_DOUBLE_EQ(r.tnr, 55.0 / 60.0);
  EXPECT_DOUBLE_EQ(r.ppv, 30.0 / 35.0);
  EXPECT_DOUBLE_EQ(r.acc, 85.0 / 100.0);
}

TEST(ClassificationMetrics, DangerVersusOthersCountsWarningsAsNegatives) {
  const BinaryCounts b = hand_matrix().danger_vs_others();
  EXPECT_EQ(b.tp, 30U);
  EXPECT_EQ(b.fn, 10U);
  EXPECT_EQ(b.fp, 9U);
  EXPECT_EQ(b.tn, 71U);
  EXPECT_EQ(b.total(), hand_matrix().frames());
}

TEST(ClassificationMetrics, EmptyDenominatorsAreNotANumber) {
  ConfusionMatrix m;
  m.add(S, S);
  const BinaryRates r = rates_of(m.danger_vs_safe());
  EXPECT_TRUE(std::isnan(r.tpr));
  EXPECT_TRUE(std::isnan(r.ppv));
  EXPECT_DOUBLE_EQ(r.tnr, 1.0);
}

TEST(ClassificationMetrics, StandardErrorOverScenes) {
  const MeanAndError m = mean_and_error({0.9, 0.7, NAN, 0.8});
  EXPECT_EQ(m.scenes, 3);
  EXPECT_NEAR(m.mean, 0.8, 1e-12);
  EXPECT_NEAR(m.standard_error, 0.1 / std::sqrt(3.0), 1e-12);  // sd 0.1 over sqrt(3)
}

// Scores StereoBM on Middlebury's Tsukuba (Scharstein & Szeliski, IJCV 2002) and checks
// score_disparity against a direct computation here.
TEST(DisparityMetrics, AgreeWithADirectComputationOnTsukuba) {
  const std::string dir = STEPGUARD_SHARED_DATA_DIR "/middlebury/tsukuba";
  const cv::Mat left = cv::imread(dir + "/scene1.row3.col3.ppm", cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(dir + "/scene1.row3.col4.ppm", cv::IMREAD_GRAYSCALE);
  const cv::Mat gt8 = cv::imread(dir + "/truedisp.row3.col3.pgm", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left.empty() || right.empty() || gt8.empty());
  cv::Mat gt;
  gt8.convertTo(gt, CV_32F, 1.0 / 16.0);  // disparity = value / 16; 0 = unknown
  cv::Mat disparity;
  cv::StereoBM::create(16, 9)->compute(left, right, disparity);

  const DisparityScore s = score_disparity(disparity, 0, gt);
  std::uint64_t known = 0, estimated = 0;
  double bad1 = 0, bad2 = 0;
  double error = 0.0;
  for (int y = 0; y < gt.rows; ++y) {
    for (int x = 0; x < gt.cols; ++x) {
      if (gt.at<float>(y, x) <= 0.0F) {
        continue;
      }
      ++known;
      const short d = disparity.at<short>(y, x);
      if (d < 0) {
        continue;
      }
      ++estimated;
      const double e = std::abs(d / 16.0 - static_cast<double>(gt.at<float>(y, x)));
      error += e;
      bad1 += e > 1.0 ? 1 : 0;
      bad2 += e > 2.0 ? 1 : 0;
    }
  }
  std::printf(
      "Tsukuba, StereoBM 16 disparities, 9x9: density %.3f bad1 %.3f bad2 %.3f "
      "MAE %.2f px\n",
      s.density, s.bad1, s.bad2, s.mean_abs_error_px);
  EXPECT_EQ(s.ground_truth_pixels, known);
  EXPECT_EQ(s.estimated_pixels, estimated);
  EXPECT_DOUBLE_EQ(s.bad1, bad1 / static_cast<double>(estimated));
  EXPECT_DOUBLE_EQ(s.bad2, bad2 / static_cast<double>(estimated));
  EXPECT_NEAR(s.mean_abs_error_px, error / static_cast<double>(estimated), 1e-9);
  // A working matcher on Tsukuba: most estimates within 2 px.
  EXPECT_LT(s.bad2, 0.25);
  EXPECT_GT(s.density, 0.5);
}

}  // namespace
}  // namespace stepguard::metrics_test
