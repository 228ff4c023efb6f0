#include "pipeline/hazards/dropoff_classifier.h"

#include <gtest/gtest.h>

#include "synthetic_disparity.h"

namespace stepguard::dropoff_classifier_test {
namespace {

class DropOffClassifierTest : public ::testing::Test {
 protected:
  RectifiedGeometry geometry_ = testing::seed_geometry();
  Mount mount_;
  DropOffParams params_;
  cv::Rect all_{0, 0, 320, 240};

  DropOffResult classify(const cv::Mat& disparity) {
    DropOffClassifier classifier(params_, geometry_, mount_);
    return classifier.classify(disparity, all_, 1);
  }
};

TEST(DropOffAlgorithm1, ShareBelowReadsTheCumulativeHistogram) {
  HeightHistogram h;
  h.counts.assign(200, 0);
  h.counts[78] = 90;  // 0.78-0.79 m: the floor
  h.counts[95] = 10;  // 0.95 m: a step down
  h.valid = 100;
  EXPECT_DOUBLE_EQ(share_below(h, 0.82, 0.01), 0.10);
  EXPECT_DOUBLE_EQ(share_below(h, 0.70, 0.01), 1.00);
  EXPECT_DOUBLE_EQ(share_below(h, 1.00, 0.01), 0.00);
  EXPECT_TRUE(sub_predict(h, 0.82, 0.05, 0.01));
  EXPECT_FALSE(sub_predict(h, 0.82, 0.10, 0.01));  // R > T_R, strictly
  HeightHistogram empty;
  empty.counts.assign(10, 0);
  EXPECT_EQ(share_below(empty, 0.5, 0.01), 0.0);
}

TEST(DropOffAlgorithm1, AThresholdOnABinEdgeIsNotRoundedADeeperBin) {
  HeightHistogram h;
  h.counts.assign(200, 0);
  h.counts[85] = 10;  // 0.85-0.86 m
  h.valid = 10;
  // 0.80 + 0.05 is 0.8500000000000001 in doubles: the bin at 0.85 m must still count.
  EXPECT_EQ(pixels_below(h, 0.80 + 0.05, 0.01), 10U);
  EXPECT_DOUBLE_EQ(share_below(h, 0.80 + 0.05, 0.01), 1.0);
  EXPECT_EQ(pixels_below(h, 0.86, 0.01), 0U);
}

TEST(DropOffAlgorithm2, LowerBandDecidesDangerWhateverTheUpperSays) {
  EXPECT_EQ(predict(true, true, false, true), DropOffState::kDanger);
  EXPECT_EQ(predict(true, true, true, true), DropOffState::kDanger);
  EXPECT_EQ(predict(true, true, false, false), DropOffState::kDanger);
  EXPECT_EQ(predict(true, false, false, false), DropOffState::kDanger);
  EXPECT_EQ(predict(false, true, true, true), DropOffState::kWarning);
  EXPECT_EQ(predict(false, false, true, true), DropOffState::kWarning);
  EXPECT_EQ(predict(false, true, false, true), DropOffState::kSafe);
  // Too little depth is unknown, never safe.
  EXPECT_EQ(predict(false, false, false, true), DropOffState::kUnknown);
  EXPECT_EQ(predict(false, true, false, false), DropOffState::kUnknown);
}

TEST_F(DropOffClassifierTest, BandsAreTheImageHalvesAtTheSeedMount) {
  DropOffClassifier classifier(params_, geometry_, mount_);
  EXPECT_EQ(classifier.lower_end_row(), 240);
  EXPECT_NEAR(classifier.lower_first_row(), 120, 2);
  EXPECT_EQ(classifier.upper_end_row(), classifier.lower_first_row());
  EXPECT_LE(classifier.upper_first_row(), 3);  // the top rows see just beyond 1.69 m
  EXPECT_DOUBLE_EQ(classifier.t_gl_m(), 0.82);
}

TEST_F(DropOffClassifierTest, FlatFloorIsSafe) {
  const DropOffResult r = classify(testing::floor_disparity(geometry_, mount_, -1.0, 0.0));
  EXPECT_EQ(r.state, DropOffState::kSafe);
  EXPECT_LT(r.lower_ratio, 0.01);
  EXPECT_LT(r.upper_ratio, 0.01);
  EXPECT_NEAR(r.lower_valid_share, 1.0, 1e-9);
}

TEST_F(DropOffClassifierTest, NearDropIsDangerWithItsDistance) {
  const DropOffResult r = classify(testing::floor_disparity(geometry_, mount_, 0.80, 0.17));
  EXPECT_EQ(r.state, DropOffState::kDanger);
  EXPECT_GT(r.lower_ratio, 0.3);
  EXPECT_NEAR(r.distance_m, 0.80, 0.02);
  EXPECT_EQ(r.side, Side::kCentre);
}

TEST_F(DropOffClassifierTest, FarDropIsWarning) {
  const DropOffResult r = classify(testing::floor_disparity(geometry_, mount_, 1.30, 0.12));
  EXPECT_EQ(r.state, DropOffState::kWarning);
  EXPECT_LT(r.lower_ratio, 0.01);
  EXPECT_NEAR(r.distance_m, 1.30, 0.02);
}

TEST_F(DropOffClassifierTest, DropBeyondTheWarningBandIsSafe) {
  EXPECT_EQ(classify(testing::floor_disparity(geometry_, mount_, 2.5, 0.17)).state,
            DropOffState::kSafe);
}

TEST_F(DropOffClassifierTest, DropShallowerThanTheGroundMarginIsSafe) {
  // 3 cm is below the 4 cm margin (T_Gl = h + 0.04); 6 cm is above it.
  EXPECT_EQ(classify(testing::floor_disparity(geometry_, mount_, 0.8, 0.03)).state,
            DropOffState::kSafe);
  EXPECT_EQ(classify(testing::floor_disparity(geometry_, mount_, 0.8, 0.06)).state,
            DropOffState::kDanger);
}

TEST_F(DropOffClassifierTest, SparseDepthIsUnknownNotSafe) {
  cv::Mat d = testing::floor_disparity(geometry_, mount_, -1.0, 0.0);
  // Keep depth on one row in five: 20% valid, under the 30% minimum.
  for (int v = 0; v < d.rows; ++v) {
    if (v % 5 != 0) {
      d.row(v).setTo(cv::Scalar(-16));
    }
  }
  const DropOffResult r = classify(d);
  EXPECT_EQ(r.state, DropOffState::kUnknown);
  EXPECT_NEAR(r.lower_valid_share, 0.2, 0.02);
}

TEST_F(DropOffClassifierTest, SparseDepthThatIsAllBelowTheFloorIsStillDanger) {
  cv::Mat d = testing::floor_disparity(geometry_, mount_, 0.70, 0.30);
  // Past a deep drop little matches: keep one row in five, 20% of the view.
  for (int v = 0; v < d.rows; ++v) {
    if (v % 5 != 0) {
      d.row(v).setTo(cv::Scalar(-16));
    }
  }
  const DropOffResult r = classify(d);
  EXPECT_LT(r.lower_valid_share, params_.min_valid_share);
  EXPECT_EQ(r.state, DropOffState::kDanger);
}

TEST_F(DropOffClassifierTest, WarningStandsWhenTheLowerBandIsUnreadable) {
  cv::Mat d = testing::floor_disparity(geometry_, mount_, 1.30, 0.17);
  DropOffClassifier classifier(params_, geometry_, mount_);
  d.rowRange(classifier.lower_first_row(), d.rows).setTo(cv::Scalar(-16));
  EXPECT_EQ(classifier.classify(d, all_, 1).state, DropOffState::kWarning);
}

TEST_F(DropOffClassifierTest, WarningDistanceComesFromTheUpperBand) {
  cv::Mat d = testing::floor_disparity(geometry_, mount_, 1.30, 0.12);
  // A noisy row low in the lower band: a third of it "below the floor", yet far too few
  // pixels to make that band positive.
  d.row(230).colRange(0, 100).setTo(cv::Scalar(16 * 20));
  const DropOffResult r = classify(d);
  ASSERT_EQ(r.state, DropOffState::kWarning);
  EXPECT_NEAR(r.distance_m, 1.30, 0.02);
}

TEST_F(DropOffClassifierTest, OnlyTheRoiIsRead) {
  cv::Mat d = testing::floor_disparity(geometry_, mount_, 0.8, 0.17);
  // The left half says "floor"; a ROI over it sees no drop.
  testing::floor_disparity(geometry_, mount_, -1.0, 0.0)(cv::Rect(0, 0, 160, 240))
      .copyTo(d(cv::Rect(0, 0, 160, 240)));
  DropOffClassifier classifier(params_, geometry_, mount_);
  EXPECT_EQ(classifier.classify(d, cv::Rect(0, 0, 160, 240), 1).state, DropOffState::kSafe);
  const DropOffResult right = classifier.classify(d, all_, 1);
  EXPECT_EQ(right.state, DropOffState::kDanger);
  EXPECT_EQ(right.side, Side::kRight);
}

TEST_F(DropOffClassifierTest, ThresholdsFollowTheMountHeight) {
  mount_.camera_height_m = 1.10;
  // A body-worn camera higher up: the flat floor stays safe and a drop is still danger.
  EXPECT_EQ(classify(testing::floor_disparity(geometry_, mount_, -1.0, 0.0)).state,
            DropOffState::kSafe);
  EXPECT_EQ(classify(testing::floor_disparity(geometry_, mount_, 0.95, 0.17)).state,
            DropOffState::kDanger);
}

TEST_F(DropOffClassifierTest, MountThatCannotSeeTheBandsIsRefused) {
  mount_.tilt_deg = 5.0;  // looks far ahead: no floor nearer than 1 m in view
  EXPECT_THROW(DropOffClassifier(params_, geometry_, mount_), std::invalid_argument);
}

TEST_F(DropOffClassifierTest, ATrackedPoseKeepsAPitchedRolledFloorSafeAndItsDropsFound) {
  // The rig pitched 5 degrees up, rolled 3 degrees and 2 cm higher than the mount.
  Mount moved = mount_;
  moved.tilt_deg -= 5.0;
  moved.roll_deg = 3.0;
  moved.camera_height_m += 0.02;
  const cv::Mat floor = testing::floor_disparity(geometry_, moved, -1.0, 0.0);
  const cv::Mat curb = testing::floor_disparity(geometry_, moved, 0.9, 0.12);
  DropOffClassifier classifier(params_, geometry_, mount_);
  classifier.set_histograms(true);
  // Against the configured mount the swung floor reads as a drop-off.
  EXPECT_EQ(classifier.classify(floor, all_, 1).state, DropOffState::kDanger);
  ASSERT_TRUE(classifier.set_mount(moved));
  EXPECT_EQ(classifier.classify(floor, all_, 1).state, DropOffState::kSafe);
  const DropOffResult danger = classifier.classify(curb, all_, 1);
  EXPECT_EQ(danger.state, DropOffState::kDanger);
  EXPECT_NEAR(danger.distance_m, 0.9, 0.05);
  // Heights stay in the configured mount's frame: the tracked floor sits in the bin of the
  // configured camera height, so T_G and trained thresholds mean the same on every frame.
  classifier.classify(floor, all_, 1);
  const HeightHistogram& lower = classifier.lower_histogram();
  const auto floor_bin = static_cast<std::size_t>(mount_.camera_height_m / params_.histogram_bin_m);
  std::uint64_t near_floor = 0;
  for (std::size_t k = floor_bin - 1; k <= floor_bin + 1; ++k) {
    near_floor += lower.counts[k];
  }
  EXPECT_GT(static_cast<double>(near_floor), 0.95 * lower.valid);
  EXPECT_DOUBLE_EQ(classifier.t_gl_m(), mount_.camera_height_m + params_.t_gl_margin_m);
}

TEST_F(DropOffClassifierTest, APoseThatLeavesNoBandIsRefusedAndTheLastKept) {
  DropOffClassifier classifier(params_, geometry_, mount_);
  Mount skyward = mount_;
  skyward.tilt_deg = 2.0;  // the floor bands leave the image
  EXPECT_FALSE(classifier.set_mount(skyward));
  EXPECT_EQ(classifier.mount().tilt_deg, mount_.tilt_deg);
  EXPECT_EQ(
      classifier.classify(testing::floor_disparity(geometry_, mount_, -1.0, 0.0), all_, 1).state,
      DropOffState::kSafe);
}

}  // namespace
}  // namespace stepguard::dropoff_classifier_test

namespace stepguard::dropoff_classifier_test {
namespace {

// Binning heights is for training and evaluation: with it off the decision, ratios and
// distance are the same, and the counts stay empty; with it on every valid pixel is in a
// bin.
TEST_F(DropOffClassifierTest, HistogramsOnlyOnRequestAndTheDecisionTheSameEitherWay) {
  const cv::Mat curb = testing::floor_disparity(geometry_, mount_, 0.80, 0.17);
  DropOffClassifier plain(params_, geometry_, mount_);
  DropOffClassifier binning(params_, geometry_, mount_);
  binning.set_histograms(true);
  const DropOffResult a = plain.classify(curb, all_, 1);
  const DropOffResult b = binning.classify(curb, all_, 1);
  EXPECT_EQ(a.state, DropOffState::kDanger);
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(a.lower_ratio, b.lower_ratio);
  EXPECT_EQ(a.upper_ratio, b.upper_ratio);
  EXPECT_EQ(a.distance_m, b.distance_m);
  EXPECT_EQ(a.side, b.side);
  const auto total = [](const HeightHistogram& h) {
    std::uint64_t n = 0;
    for (const std::uint32_t c : h.counts) {
      n += c;
    }
    return n;
  };
  EXPECT_EQ(total(plain.lower_histogram()), 0U);
  EXPECT_GT(plain.lower_histogram().valid, 0U);
  EXPECT_EQ(total(binning.lower_histogram()), binning.lower_histogram().valid);
  EXPECT_EQ(total(binning.upper_histogram()), binning.upper_histogram().valid);
}

}  // namespace
}  // namespace stepguard::dropoff_classifier_test
