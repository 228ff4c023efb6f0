// The online calibration check (issue 25) piece by piece: the rows' offset measured on a real
// image (Middlebury's teddy, ../shared/data/middlebury, see its SOURCES.txt) shifted by known
// sub-pixel amounts, with and without a gain difference between the views; the monitor's
// fit, verdicts and correction; the rectifier applying a correction; the margins' tolerance.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/geometry/ground_geometry.h"
#include "pipeline/health/calibration_monitor.h"
#include "pipeline/health/calibration_tolerance.h"
#include "pipeline/health/row_alignment.h"
#include "pipeline/stereo/stereo_rectifier.h"
#include "support/test_paths.h"

namespace stepguard::calibration_check_test {
namespace {

const std::string kTeddy = STEPGUARD_SHARED_DATA_DIR "/middlebury/teddy/im2.png";

cv::Mat teddy() {
  cv::Mat grey = cv::imread(kTeddy, cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(grey.empty()) << kTeddy;
  return grey;
}

// The right view of a fronto-parallel plane at disparity d, its rows moved by
// dy(u, v) = shift + rotation * (u - cx) + scale * (v - cy): right(u - d, v + dy) = left(u, v).
cv::Mat right_view(const cv::Mat& left, double d, const RowOffsetModel& rows, double gain = 1.0,
                   double offset = 0.0) {
  cv::Mat map_x(left.size(), CV_32FC1), map_y(left.size(), CV_32FC1);
  const double cx = 0.5 * (left.cols - 1), cy = 0.5 * (left.rows - 1);
  for (int v = 0; v < left.rows; ++v) {
    for (int u = 0; u < left.cols; ++u) {
      // The right pixel (u, v) shows the left one at (u + d, v - dy), near enough.
      map_x.at<float>(v, u) = static_cast<float>(u + d);
      map_y.at<float>(v, u) = static_cast<float>(v - rows.at(u + d - cx, v - cy));
    }
  }
  cv::Mat right;
  cv::remap(left, right, map_x, map_y, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  right.convertTo(right, CV_8U, gain, offset);
  return right;
}

cv::Mat constant_disparity(cv::Size size, double d) {
  return cv::Mat(size, CV_16S, cv::Scalar(static_cast<int>(std::lround(d * 16))));
}

double median_dy(const std::vector<RowOffsetSample>& samples) {
  std::vector<float> dy;
  for (const RowOffsetSample& s : samples) {
    dy.push_back(s.dy_px);
  }
  std::nth_element(dy.begin(), dy.begin() + static_cast<std::ptrdiff_t>(dy.size() / 2), dy.end());
  return dy[dy.size() / 2];
}

class RowOffsetOnTeddy : public ::testing::TestWithParam<double> {};

TEST_P(RowOffsetOnTeddy, IsMeasuredToAFewHundredthsOfAPixel) {
  const cv::Mat left = teddy();
  const double truth = GetParam();
  const cv::Mat right = right_view(left, 12.3, {truth, 0.0, 0.0});
  RowAlignment alignment(RowAlignmentParams{});
  const auto& samples = alignment.measure(left, right, constant_disparity(left.size(), 12.3),
                                          cv::Rect(cv::Point(0, 0), left.size()), 16, nullptr);
  ASSERT_GE(samples.size(), 30U) << "too few textured points on teddy";
  EXPECT_NEAR(median_dy(samples), truth, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Offsets, RowOffsetOnTeddy,
                         ::testing::Values(0.0, 0.25, -0.6, 1.0, 2.4, -4.0, 7.5));

TEST(RowAlignment, AGainAndExposureDifferenceDoesNotBiasIt) {
  const cv::Mat left = teddy();
  const cv::Mat right = right_view(left, 9.0, {0.8, 0.0, 0.0}, 1.25, -12.0);
  RowAlignment alignment(RowAlignmentParams{});
  const auto& samples = alignment.measure(left, right, constant_disparity(left.size(), 9.0),
                                          cv::Rect(cv::Point(0, 0), left.size()), 16, nullptr);
  ASSERT_GE(samples.size(), 30U);
  EXPECT_NEAR(median_dy(samples), 0.8, 0.05);
}

TEST(RowAlignment, AWrongStartingDisparityIsFoundByTheSearch) {
  const cv::Mat left = teddy();
  const cv::Mat right = right_view(left, 10.0, {-1.2, 0.0, 0.0});
  RowAlignment alignment(RowAlignmentParams{});
  // The matcher's disparity 1.6 px off (it was matched on misaligned rows).
  const auto& samples = alignment.measure(left, right, constant_disparity(left.size(), 11.6),
                                          cv::Rect(cv::Point(0, 0), left.size()), 16, nullptr);
  ASSERT_GE(samples.size(), 30U);
  EXPECT_NEAR(median_dy(samples), -1.2, 0.05);
}

TEST(RowAlignment, AFaintSurfaceIsMeasuredAtTheFaintGradient) {
  // Teddy at a quarter of its contrast, as faint as a real carpet: few of its patches reach
  // min_gradient, so the look is made again at faint_min_gradient.
  cv::Mat faint;
  teddy().convertTo(faint, CV_8U, 0.25, 100.0);
  const cv::Mat right = right_view(faint, 9.0, {0.7, 0.0, 0.0});
  const cv::Mat disparity = constant_disparity(faint.size(), 9.0);
  const cv::Rect all(cv::Point(0, 0), faint.size());
  RowAlignmentParams strict;
  strict.faint_min_gradient = strict.min_gradient;  // no second look
  RowAlignment only_strict(strict);
  const std::size_t strict_samples =
      only_strict.measure(faint, right, disparity, all, 16, nullptr).size();
  EXPECT_LT(only_strict.textured_points(), strict.faint_points);
  RowAlignment alignment(RowAlignmentParams{});
  const auto& samples = alignment.measure(faint, right, disparity, all, 16, nullptr);
  std::printf("faint teddy: %zu samples at the strict gradient, %zu with the faint one\n",
              strict_samples, samples.size());
  ASSERT_GE(samples.size(), 2 * strict_samples + 10);
  EXPECT_NEAR(median_dy(samples), 0.7, 0.08);
}

TEST(RowAlignment, NoTextureGivesNoSample) {
  const cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(128));
  RowAlignment alignment(RowAlignmentParams{});
  EXPECT_TRUE(alignment
                  .measure(flat, flat, constant_disparity(flat.size(), 5.0),
                           cv::Rect(0, 0, 320, 240), 16, nullptr)
                  .empty());
  // Texture along the rows only (vertical stripes repeat along v): no row offset can be seen.
  cv::Mat columns(240, 320, CV_8UC1);
  for (int u = 0; u < columns.cols; ++u) {
    columns.col(u) = (u / 3) % 2 != 0 ? 200 : 40;
  }
  EXPECT_TRUE(alignment
                  .measure(columns, columns, constant_disparity(columns.size(), 6.0),
                           cv::Rect(0, 0, 320, 240), 16, nullptr)
                  .empty());
}

RectifiedGeometry geometry_of(cv::Size size) {
  RectifiedGeometry g;
  g.size = size;
  g.fx_px = g.fy_px = 0.9 * size.width;
  g.cx_px = 0.5 * (size.width - 1);
  g.cy_px = 0.5 * (size.height - 1);
  g.baseline_m = 0.12;
  return g;
}

// The monitor over frames of teddy with a known misalignment, the correction it asks for fed
// back as the service's rectifier would apply it (here: the next frame rendered with the rows
// less the correction).
CalibrationHealth monitor_teddy(const RowOffsetModel& rows, const CalibrationCheckParams& params,
                                int frames) {
  const cv::Mat left = teddy();
  CalibrationMonitor monitor(params, RowAlignmentParams{}, geometry_of(left.size()), left.size(),
                             1.0);
  RowOffsetModel applied;
  CalibrationHealth health;
  for (int i = 0; i < frames; ++i) {
    const std::int64_t t_ns = static_cast<std::int64_t>(i) * 50'000'000;
    if (!monitor.due(t_ns)) {
      continue;
    }
    const RowOffsetModel left_over{rows.shift_px - applied.shift_px,
                                   rows.rotation - applied.rotation, rows.scale - applied.scale};
    const cv::Mat right = right_view(left, 10.0, left_over);
    health = monitor.check(t_ns, left, right, constant_disparity(left.size(), 10.0),
                           cv::Rect(cv::Point(0, 0), left.size()), 16, nullptr, applied);
    if (health.state == CalibrationState::kCorrected || health.state == CalibrationState::kGood) {
      applied = health.correction;
    }
  }
  return health;
}

TEST(CalibrationMonitor, MeasuresAShiftAndARotationAndCorrectsThem) {
  const RowOffsetModel rows{0.7, 0.002, 0.0};  // 0.7 px, and 0.2 px over 100 columns
  const CalibrationHealth h = monitor_teddy(rows, CalibrationCheckParams{}, 60);
  EXPECT_EQ(h.state, CalibrationState::kCorrected);
  EXPECT_NEAR(h.measured.shift_px, 0.7, 0.05);
  EXPECT_NEAR(h.measured.rotation, 0.002, 0.0004);
  EXPECT_NEAR(h.correction.shift_px, h.measured.shift_px, 1e-9);
  EXPECT_GT(h.samples, 120);
}

TEST(CalibrationMonitor, BeyondWhatItCorrectsItAsksForACheck) {
  const CalibrationHealth h = monitor_teddy({3.0, 0.0, 0.0}, CalibrationCheckParams{}, 20);
  EXPECT_EQ(h.state, CalibrationState::kNeedsCheck);
  EXPECT_NEAR(h.max_offset_px, 3.0, 0.1);
  EXPECT_EQ(h.correction.shift_px, 0.0) << "a rig to be checked is not corrected";
}

TEST(CalibrationMonitor, AScaleWhoseDisparityBiasExceedsTheToleranceAsksForACheck) {
  // 1 % of scale: 2.25 px of disparity bias at teddy's sides, above the 1 px tolerated.
  const CalibrationHealth h = monitor_teddy({0.0, 0.0, 0.01}, CalibrationCheckParams{}, 20);
  EXPECT_NEAR(h.measured.scale, 0.01, 0.002);
  EXPECT_EQ(h.state, CalibrationState::kNeedsCheck);
}

TEST(CalibrationMonitor, AnAlignedPairIsGoodAndLeftAlone) {
  const CalibrationHealth h = monitor_teddy({}, CalibrationCheckParams{}, 40);
  EXPECT_EQ(h.state, CalibrationState::kGood);
  EXPECT_LT(h.max_offset_px, 0.1);
}

TEST(CalibrationMonitor, SaysNothingBeforeItHasSamples) {
  const cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(90));
  CalibrationMonitor monitor(CalibrationCheckParams{}, RowAlignmentParams{},
                             geometry_of(flat.size()), flat.size(), 1.0);
  const CalibrationHealth& h = monitor.check(0, flat, flat, constant_disparity(flat.size(), 4.0),
                                             cv::Rect(0, 0, 320, 240), 16, nullptr, {});
  EXPECT_EQ(h.state, CalibrationState::kUnchecked);
}

TEST(CalibrationMonitor, LooksEveryFrameWhileWarmingUpThenOnceAnInterval) {
  const cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(90));
  CalibrationCheckParams params;
  params.warmup_frames = 3;
  params.interval_s = 1.0;
  CalibrationMonitor monitor(params, RowAlignmentParams{}, geometry_of(flat.size()), flat.size(),
                             1.0);
  int looks = 0;
  for (int i = 0; i < 60; ++i) {  // 3 s at 20 Hz
    const std::int64_t t = static_cast<std::int64_t>(i) * 50'000'000;
    if (monitor.due(t)) {
      monitor.check(t, flat, flat, constant_disparity(flat.size(), 4.0), cv::Rect(0, 0, 320, 240),
                    16, nullptr, {});
      ++looks;
    }
  }
  EXPECT_EQ(looks, 3 + 2);  // the warmup (0, 0.05, 0.1 s), then 1.1 and 2.1 s
}

// The floor's disparity of a plane, bent by `bend_px` at the view's sides (a parabola in u, as
// residual distortion bends it), 1/16 px.
cv::Mat floor_disparity16(const DisparityPlane& plane, cv::Size size, double bend_px) {
  cv::Mat d(size, CV_16S);
  for (int v = 0; v < size.height; ++v) {
    for (int u = 0; u < size.width; ++u) {
      const double x = (u - 0.5 * (size.width - 1)) / (0.5 * size.width);
      d.at<std::int16_t>(v, u) =
          static_cast<std::int16_t>(std::lround(16.0 * (plane.at(u, v) + bend_px * x * x)));
    }
  }
  return d;
}

// The floor bias after ten looks at a floor `bend_px` bent, through a predicted plane
// pitched and rolled away from the floor by `pitch_px` and `roll_px` (px of disparity over
// the view's height and width), as a tracker a few frames behind a walking rig predicts it.
double floor_bias_after(double bend_px, double pitch_px, double roll_px) {
  const cv::Size size(320, 240);
  const cv::Mat flat(size, CV_8UC1, cv::Scalar(90));  // no rows to align: floor only
  CalibrationCheckParams params;
  params.warmup_frames = 10;
  CalibrationMonitor monitor(params, RowAlignmentParams{}, geometry_of(size), size, 1.0);
  const DisparityPlane floor{0.0, 0.12, -2.0};
  const DisparityPlane predicted{floor.a + roll_px / size.width, floor.b + pitch_px / size.height,
                                 floor.c - 0.5 * pitch_px};
  const cv::Mat disparity = floor_disparity16(floor, size, bend_px);
  CalibrationHealth h;
  for (int i = 0; i < 10; ++i) {
    h = monitor.check(static_cast<std::int64_t>(i) * 50'000'000, flat, flat, disparity,
                      cv::Rect(0, 0, 320, 240), 16, &predicted, {});
  }
  return h.floor_bias_px;
}

TEST(FloorBias, APlaneTheTrackerHasNotCaughtUpWithIsNoBias) {
  EXPECT_LT(floor_bias_after(0.0, 0.0, 0.0), 0.05);
  EXPECT_LT(floor_bias_after(0.0, 2.0, 0.0), 0.1) << "a pitch behind";
  EXPECT_LT(floor_bias_after(0.0, 0.0, 2.0), 0.1) << "a roll behind";
}

TEST(FloorBias, ABendAcrossTheColumnsIsTheRigs) {
  // 1.5 px at the sides (camera and working pixels are one here): the fifths' medians, at
  // 0.96, 0.24, 0, 0.24, 0.96 px, lie 0.48 px from the line through them at most.
  const double bias = floor_bias_after(1.5, 1.0, 0.5);
  EXPECT_NEAR(bias, 0.48, 0.07);
}

TEST(StereoRectifier, ARowCorrectionMovesTheRightViewsRows) {
  const cv::Mat left = teddy()(cv::Rect(0, 0, 448, 372)).clone();
  StereoCalibration c;
  c.left.K = cv::Matx33d(400, 0, 223.5, 0, 400, 185.5, 0, 0, 1);
  c.left.D.assign(5, 0.0);
  c.right = c.left;
  c.T = cv::Vec3d(-0.1, 0, 0);
  c.image_size = left.size();
  StereoRectifier rectifier(c, RectifierParams{448, 372});
  ASSERT_FALSE(rectifier.remaps());
  cv::Mat l, r;
  rectifier.rectify(left, left, l, r);
  EXPECT_EQ(cv::norm(r, left, cv::NORM_INF), 0.0) << "no correction: the view as it came";
  rectifier.set_row_correction({2.0, 0.0, 0.0});
  rectifier.rectify(left, left, l, r);
  // The corrected view at row v is the input's row v + 2.
  const cv::Rect inside(10, 10, 420, 340);
  const cv::Rect below(10, 12, 420, 340);
  EXPECT_LE(cv::norm(r(inside), left(below), cv::NORM_INF), 1.0);
  EXPECT_EQ(cv::norm(l, left, cv::NORM_INF), 0.0) << "the left view is never moved";
  rectifier.set_row_correction({});
  rectifier.rectify(left, left, l, r);
  EXPECT_EQ(cv::norm(r, left, cv::NORM_INF), 0.0) << "a zero correction restores the view";
}

TEST(DisparityTolerance, FollowsTheFloorsDisparityAtTheFarEndOfTheBands) {
  RectifiedGeometry g = geometry_of(cv::Size(320, 240));
  g.fx_px = g.fy_px = 500.0;
  const Mount mount;  // 0.78 m, 38 degrees
  const double tolerance = disparity_tolerance_px(g, mount, 1.69, 0.04);
  const double row = row_for_floor_distance(1.69, g, mount);
  const double d_far = floor_disparity_plane(mount, g).at(g.cx_px, row);
  EXPECT_NEAR(tolerance, d_far * 0.04 / 0.78, 1e-9);
  // A quarter of the baseline, a quarter of the tolerance: a short rig tolerates less.
  g.baseline_m = 0.03;
  EXPECT_NEAR(disparity_tolerance_px(g, mount, 1.69, 0.04), tolerance / 4.0, 1e-9);
  // The farther the bands reach, the smaller the disparity there, and the less it tolerates.
  EXPECT_LT(disparity_tolerance_px(g, mount, 3.0, 0.04),
            0.7 * disparity_tolerance_px(g, mount, 1.69, 0.04));
}

}  // namespace
}  // namespace stepguard::calibration_check_test
