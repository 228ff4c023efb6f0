#include "pipeline/ground/ground_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace stepguard::ground_tracker_test {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kFrameS = 0.05;  // 20 frames per second

// A walker's rig: tilt swings +-5 deg at the step frequency (twice the stride's), roll
// +-2 deg at the stride's, the height bobs 2 cm.
Mount walking_mount(double t) {
  const double stride_hz = 0.9;
  Mount m;
  m.tilt_deg = 38.0 + 5.0 * std::sin(2.0 * kTwoPi * stride_hz * t);
  m.roll_deg = 2.0 * std::sin(kTwoPi * stride_hz * t + 0.4);
  m.camera_height_m = 0.78 + 0.02 * std::sin(2.0 * kTwoPi * stride_hz * t + 1.0);
  return m;
}

GroundFit fit_of(const Mount& m) {
  GroundFit fit;
  fit.found = true;
  fit.refusal = GroundFitRefusal::kNone;
  fit.mount = m;
  fit.inlier_share = 0.9;
  return fit;
}

std::int64_t ns(double t) {
  return static_cast<std::int64_t>(std::llround(t * 1e9));
}

class GroundTrackerTest : public ::testing::Test {
 protected:
  std::mt19937 random_{7};
  std::normal_distribution<double> angle_noise_{0.0, 0.4}, height_noise_{0.0, 0.005};

  GroundFit noisy_fit(double t) {
    Mount m = walking_mount(t);
    m.tilt_deg += angle_noise_(random_);
    m.roll_deg += angle_noise_(random_);
    m.camera_height_m += height_noise_(random_);
    return fit_of(m);
  }
};

TEST_F(GroundTrackerTest, FollowsAWalkersPitchAndRoll) {
  GroundTracker tracker(GroundTrackerParams{}, GaitParams{}, Mount{});
  double worst_tilt = 0.0, worst_height = 0.0;
  for (double t = 0.0; t < 10.0; t += kFrameS) {
    const GroundEstimate& e = tracker.update(ns(t), noisy_fit(t));
    ASSERT_EQ(e.state, GroundState::kTracked) << t;
    if (t > 2.0) {
      worst_tilt = std::max(worst_tilt, std::abs(e.mount.tilt_deg - walking_mount(t).tilt_deg));
      worst_height = std::max(worst_height,
                              std::abs(e.mount.camera_height_m - walking_mount(t).camera_height_m));
    }
  }
  std::printf("tracked walk: worst tilt error %.2f deg, height %.1f mm\n", worst_tilt,
              worst_height * 1000.0);
  EXPECT_LT(worst_tilt, 1.5);
  EXPECT_LT(worst_height, 0.015);  // the bob is tracked by constant rates only
  EXPECT_EQ(tracker.estimate().gait, GaitState::kWalking);
}

TEST_F(GroundTrackerTest, AJumpWalkingCannotMakeIsRejected) {
  GroundTracker tracker(GroundTrackerParams{}, GaitParams{}, Mount{});
  double t = 0.0;
  for (; t < 3.0; t += kFrameS) {
    tracker.update(ns(t), fit_of(Mount{}));
  }
  // The floor beyond a 6 cm lip fills the fit's region: 6 cm deeper in one frame.
  Mount lower;
  lower.camera_height_m += 0.06;
  const GroundEstimate& e = tracker.update(ns(t), fit_of(lower));
  EXPECT_TRUE(e.fit_rejected);
  EXPECT_EQ(e.state, GroundState::kPredicted);
  EXPECT_NEAR(e.mount.camera_height_m, 0.78, 0.005);
}

// After a gap next to a 4 cm curb the first fit found can be a plane tilted to pass
// between the two levels (seen on the generated curb at 320x240: 2.4 deg off, RMS
// residual 8.8 mm against the usual 1.1 mm). Held for the following gap it hid the curb
// for a second; its residual gives it away.
TEST_F(GroundTrackerTest, AFitStraddlingTwoLevelsIsRejectedByItsResidual) {
  for (const double ratio : {2.5, 0.0}) {
    GroundTrackerParams params;
    params.max_residual_ratio = ratio;
    GroundTracker tracker(params, GaitParams{}, Mount{});
    double t = 0.0;
    for (; t < 2.0; t += kFrameS) {
      GroundFit fit = fit_of(Mount{});
      fit.rms_residual_m = 0.0011;
      tracker.update(ns(t), fit);
    }
    for (int gap = 0; gap < 6; ++gap, t += kFrameS) {
      tracker.update(ns(t), GroundFit{});
    }
    Mount straddle;
    straddle.tilt_deg -= 2.4;
    straddle.camera_height_m -= 0.007;
    GroundFit fit = fit_of(straddle);
    fit.rms_residual_m = 0.0088;
    const GroundEstimate& e = tracker.update(ns(t), fit);
    if (ratio > 0.0) {
      EXPECT_TRUE(e.fit_rejected);
      EXPECT_EQ(e.state, GroundState::kPredicted);
      EXPECT_NEAR(e.mount.tilt_deg, 38.0, 0.1);
    } else {
      EXPECT_FALSE(e.fit_rejected);  // the failure the test is there for
      EXPECT_LT(e.mount.tilt_deg, 37.0);
    }
  }
}

TEST_F(GroundTrackerTest, TheGaitModelCarriesTheGroundThroughAGap) {
  // Tracked for 8 s, then 0.6 s with no ground in view: the prediction's tilt error, with
  // the gait model and with constant rates only.
  double errors[2] = {0.0, 0.0};
  for (const bool use_gait : {true, false}) {
    GroundTrackerParams params;
    params.use_gait = use_gait;
    GroundTracker tracker(params, GaitParams{}, Mount{});
    double t = 0.0;
    for (; t < 8.0; t += kFrameS) {
      tracker.update(ns(t), noisy_fit(t));
    }
    double sum_sq = 0.0;
    int n = 0;
    for (const double end = t + 0.6; t < end; t += kFrameS) {
      GroundFit none;
      none.refusal = GroundFitRefusal::kTooFewPoints;
      const GroundEstimate& e = tracker.update(ns(t), none);
      EXPECT_EQ(e.state, GroundState::kPredicted);
      sum_sq += std::pow(e.mount.tilt_deg - walking_mount(t).tilt_deg, 2);
      ++n;
    }
    errors[use_gait ? 0 : 1] = std::sqrt(sum_sq / n);
  }
  std::printf("0.6 s without ground: tilt error %.2f deg with the gait model, %.2f deg without\n",
              errors[0], errors[1]);
  EXPECT_LT(errors[0], 1.0);
  EXPECT_GT(errors[1], 2.0 * errors[0]);
}

TEST_F(GroundTrackerTest, LongWithoutGroundIsLostAndFallsBackToTheMount) {
  Mount configured;
  GroundTracker tracker(GroundTrackerParams{}, GaitParams{}, configured);
  Mount pitched = configured;
  pitched.tilt_deg = 42.0;
  double t = 0.0;
  for (; t < 2.0; t += kFrameS) {
    tracker.update(ns(t), fit_of(pitched));
  }
  EXPECT_NEAR(tracker.estimate().mount.tilt_deg, 42.0, 0.2);
  GroundFit none;
  for (const double end = t + 2.0; t < end; t += kFrameS) {
    tracker.update(ns(t), none);
  }
  EXPECT_EQ(tracker.estimate().state, GroundState::kLost);
  EXPECT_EQ(tracker.estimate().mount.tilt_deg, configured.tilt_deg);
  EXPECT_NEAR(tracker.estimate().lost_s, 1.0, 0.1);
  // The next floor is taken at once.
  const GroundEstimate& back = tracker.update(ns(t), fit_of(pitched));
  EXPECT_EQ(back.state, GroundState::kTracked);
  EXPECT_NEAR(back.mount.tilt_deg, 42.0, 0.5);
}

TEST_F(GroundTrackerTest, OffMeansTheConfiguredMount) {
  GroundTrackerParams params;
  params.enabled = false;
  Mount configured;
  GroundTracker tracker(params, GaitParams{}, configured);
  Mount pitched = configured;
  pitched.tilt_deg = 44.0;
  const GroundEstimate& e = tracker.update(ns(0.0), fit_of(pitched));
  EXPECT_EQ(e.state, GroundState::kFixed);
  EXPECT_EQ(e.mount.tilt_deg, configured.tilt_deg);
  EXPECT_EQ(tracker.predict(ns(1.0)).tilt_deg, configured.tilt_deg);
}

}  // namespace
}  // namespace stepguard::ground_tracker_test
