// The ground tracker with a gyroscope on the frames: a gap in the fits is bridged by what
// the rig did, not by what walking usually does, and the gyroscope's bias is learned.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "pipeline/ground/ground_tracker.h"
#include "pipeline/ground/gyro_integrator.h"

namespace stepguard::ground_tracker_gyro_test {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kDegree = std::numbers::pi / 180.0;
constexpr double kFrameS = 0.05;
constexpr double kStumbleS = 8.1;  // inside the gap the test leaves in the fits

// A walker's rig (as in ground_tracker_test.cpp), who stumbles at kStumbleS: the rig
// pitches 6 degrees further down and back within 0.4 s, which no gait model foresees.
Mount true_mount(double t) {
  const double stride_hz = 0.9;
  Mount m;
  m.tilt_deg = 38.0 + 5.0 * std::sin(2.0 * kTwoPi * stride_hz * t);
  m.roll_deg = 2.0 * std::sin(kTwoPi * stride_hz * t + 0.4);
  m.camera_height_m = 0.78 + 0.02 * std::sin(2.0 * kTwoPi * stride_hz * t + 1.0);
  if (t > kStumbleS && t < kStumbleS + 0.4) {
    m.tilt_deg += 6.0 * std::sin(std::numbers::pi * (t - kStumbleS) / 0.4);
  }
  return m;
}

// The camera's angular rate that turns true_mount as it does, with no turn about the
// image's y (no yaw): inverting tilt' = -w_x cos(roll) and
// roll' = w_z - w_x sin(roll) tan(tilt) (the derivative of d' = -w x d for w_y = 0).
cv::Vec3d true_rate_rad_s(double t) {
  constexpr double h = 1e-5;
  const Mount before = true_mount(t - h), after = true_mount(t + h), now = true_mount(t);
  const double tilt_rate = (after.tilt_deg - before.tilt_deg) / (2.0 * h) * kDegree;
  const double roll_rate = (after.roll_deg - before.roll_deg) / (2.0 * h) * kDegree;
  const double roll = now.roll_deg * kDegree, tilt = now.tilt_deg * kDegree;
  const double w_x = -tilt_rate / std::cos(roll);
  return {w_x, 0.0, roll_rate + w_x * std::sin(roll) * std::tan(tilt)};
}

std::int64_t ns(double t) {
  return static_cast<std::int64_t>(std::llround(t * 1e9));
}

struct GapResult {
  double rms_tilt_deg = 0.0;  // over the gap
  double max_tilt_deg = 0.0;
  double tilt_bias_dps = 0.0;  // the tracker's estimate at the end of the gap
  bool gyro_used = false;
};

// 8 s of noisy fits, 0.6 s without any (the stumble falls in it), then fits again; the
// gyroscope (200 Hz, biased 1.5 deg/s about x and -1 deg/s about z, 0.3 deg/s noise) on
// every frame when with_gyro.
// tracked_every > 1: the tracker sees only every n-th frame, as a realtime pipeline that
// falls behind drops frames (with their intervals) between the source and the tracker.
GapResult walk_through_a_gap(bool with_gyro, bool use_gait, int tracked_every = 1) {
  GroundTrackerParams params;
  params.use_gait = use_gait;
  GroundTracker tracker(params, GaitParams{}, Mount{});
  GyroIntegrator gyro;
  std::mt19937 random(11);
  std::normal_distribution<double> angle_noise(0.0, 0.4), height_noise(0.0, 0.005),
      rate_noise(0.0, 0.3 * kDegree);
  const cv::Vec3d bias(1.5 * kDegree, 0.0, -1.0 * kDegree);
  std::int64_t next_sample_ns = 0;
  GapResult result;
  double sum_sq = 0.0;
  int n = 0;
  for (int frame = 0; frame * kFrameS < 9.5; ++frame) {
    const double t = frame * kFrameS;
    for (; next_sample_ns <= ns(t); next_sample_ns += 5'000'000) {
      ImuSample s;
      s.t_ns = next_sample_ns;
      s.gyro_rad_s = true_rate_rad_s(static_cast<double>(next_sample_ns) * 1e-9) + bias +
                     cv::Vec3d(rate_noise(random), rate_noise(random), rate_noise(random));
      gyro.add(s);
    }
    const GyroInterval interval = with_gyro ? gyro.take() : GyroInterval{};
    if (frame % tracked_every != 0) {
      continue;  // dropped before the tracker
    }
    const bool gap = t >= 8.0 && t < 8.6;
    GroundFit fit;
    if (!gap) {
      fit.found = true;
      fit.mount = true_mount(t);
      fit.mount.tilt_deg += angle_noise(random);
      fit.mount.roll_deg += angle_noise(random);
      fit.mount.camera_height_m += height_noise(random);
      fit.inlier_share = 0.9;
    } else {
      fit.refusal = GroundFitRefusal::kTooFewPoints;
    }
    const GroundEstimate& e = tracker.update(ns(t), fit, interval);
    if (gap) {
      EXPECT_EQ(e.state, GroundState::kPredicted) << t;
      const double error = e.mount.tilt_deg - true_mount(t).tilt_deg;
      sum_sq += error * error, ++n;
      result.max_tilt_deg = std::max(result.max_tilt_deg, std::abs(error));
      result.tilt_bias_dps = e.tilt_bias_dps;
      result.gyro_used = e.gyro;
    } else if (t > 2.0) {
      EXPECT_EQ(e.state, GroundState::kTracked) << t;
    }
  }
  result.rms_tilt_deg = std::sqrt(sum_sq / n);
  return result;
}

TEST(GroundTrackerGyro, AStumbleInAGapIsFollowedByTheGyroscopeNotByTheGaitModel) {
  const GapResult gyro = walk_through_a_gap(true, true);
  const GapResult gait = walk_through_a_gap(false, true);
  const GapResult rates = walk_through_a_gap(false, false);
  const GapResult dropping = walk_through_a_gap(true, true, 3);
  std::printf(
      "0.6 s without ground, a 6 deg stumble in it: tilt error RMS %.2f deg (max %.2f) with the "
      "gyroscope, %.2f (max %.2f) with the gait model, %.2f (max %.2f) with held rates; "
      "tilt bias learned %.2f deg/s (true -1.50); with two frames in three dropped before the "
      "tracker %.2f deg (max %.2f)\n",
      gyro.rms_tilt_deg, gyro.max_tilt_deg, gait.rms_tilt_deg, gait.max_tilt_deg,
      rates.rms_tilt_deg, rates.max_tilt_deg, gyro.tilt_bias_dps, dropping.rms_tilt_deg,
      dropping.max_tilt_deg);
  EXPECT_TRUE(gyro.gyro_used);
  EXPECT_FALSE(gait.gyro_used);
  EXPECT_LT(gyro.rms_tilt_deg, 0.6);
  EXPECT_LT(gyro.max_tilt_deg, 1.2);
  EXPECT_GT(gait.rms_tilt_deg, 3.0 * gyro.rms_tilt_deg);
  EXPECT_GT(gait.max_tilt_deg, 4.0);  // the stumble, missed
  // A 1.5 deg/s bias about x is a -1.5 deg/s bias of the tilt rate (tilt' = -w_x cos(roll)).
  EXPECT_NEAR(gyro.tilt_bias_dps, -1.5, 0.4);
  // The dropped frames' turns are not lost: the tracker takes the rotation since the last
  // frame it saw.
  EXPECT_TRUE(dropping.gyro_used);
  EXPECT_LT(dropping.rms_tilt_deg, 0.6);
  EXPECT_LT(dropping.max_tilt_deg, 1.2);
}

TEST(GroundTrackerGyro, AFloorThatTiltsUnderTheCameraIsFollowedNotRefused) {
  // Walking onto a 4.8 deg ramp at 30 frames/s: the tilt over the floor changes within
  // 0.5 s while the camera, and so the gyroscope, does not turn at all. The gyroscope-tight
  // prediction refuses the first fits as jumps; a few refusals in a row at a sound height
  // reopen the angles, so the tilt follows instead of being held 4.8 deg wrong until the
  // ground is lost (as it was before that rule: 31 fits refused).
  GroundTracker tracker(GroundTrackerParams{}, GaitParams{}, Mount{});
  GyroIntegrator gyro;
  std::mt19937 random(5);
  std::normal_distribution<double> angle_noise(0.0, 0.4), rate_noise(0.0, 0.3 * kDegree);
  const auto ramp_deg = [](double t) { return 4.8 * std::clamp((t - 3.0) / 0.5, 0.0, 1.0); };
  std::int64_t next_sample_ns = 0;
  int refused = 0;
  double worst = 0.0, worst_after = 0.0;
  constexpr double kFrame30S = 1.0 / 30.0;
  for (int frame = 0; frame * kFrame30S < 6.0; ++frame) {
    const double t = frame * kFrame30S;
    for (; next_sample_ns <= ns(t); next_sample_ns += 5'000'000) {
      ImuSample s;
      s.t_ns = next_sample_ns;
      s.gyro_rad_s = cv::Vec3d(rate_noise(random), rate_noise(random), rate_noise(random));
      gyro.add(s);
    }
    GroundFit fit;
    fit.found = true;
    fit.mount.tilt_deg = 38.0 - ramp_deg(t) + angle_noise(random);
    fit.inlier_share = 0.9;
    const GroundEstimate& e = tracker.update(ns(t), fit, gyro.take());
    if (t > 1.0) {
      ASSERT_NE(e.state, GroundState::kLost) << t;
      EXPECT_TRUE(e.gyro);
      refused += e.state != GroundState::kTracked;
      const double error = std::abs(e.mount.tilt_deg - (38.0 - ramp_deg(t)));
      worst = std::max(worst, error);
      if (t > 4.0) {
        worst_after = std::max(worst_after, error);
      }
    }
  }
  std::printf(
      "onto a 4.8 deg ramp in 0.5 s: %d fits refused, tilt error at most %.2f deg during it, "
      "%.2f deg once on it\n",
      refused, worst, worst_after);
  EXPECT_LE(refused, 3);
  EXPECT_LT(worst, 3.0);
  EXPECT_LT(worst_after, 0.5);
}

TEST(GroundTrackerGyro, AnUnlearnedBiasWouldDriftTheGap) {
  // The same walk with the bias estimate switched off (its prior pinned at zero): the
  // bias integrates over the gap, which is what learning it from the fits removes.
  GroundTrackerParams params;
  params.gyro_bias_sigma_dps = 0.01;
  params.gyro_bias_drift_dps = 0.0;
  GroundTracker tracker(params, GaitParams{}, Mount{});
  GyroIntegrator gyro;
  std::int64_t next_sample_ns = 0;
  double worst = 0.0, before_gap = 0.0;
  for (int frame = 0; frame * kFrameS < 9.0; ++frame) {
    const double t = frame * kFrameS;
    for (; next_sample_ns <= ns(t); next_sample_ns += 5'000'000) {
      ImuSample s;
      s.t_ns = next_sample_ns;
      s.gyro_rad_s = true_rate_rad_s(static_cast<double>(next_sample_ns) * 1e-9) +
                     cv::Vec3d(5.0 * kDegree, 0.0, 0.0);
      gyro.add(s);
    }
    GroundFit fit;
    if (t < 8.0) {
      fit.found = true;
      fit.mount = true_mount(t);
      fit.inlier_share = 0.9;
    }
    const GroundEstimate& e = tracker.update(ns(t), fit, gyro.take());
    if (t > 7.9 && t < 8.0) {
      // Still tracking just before the gap: the drift below is the gap's.
      ASSERT_EQ(e.state, GroundState::kTracked) << t;
      before_gap = std::abs(e.mount.tilt_deg - true_mount(t).tilt_deg);
    }
    if (t >= 8.0) {
      worst = std::max(worst, std::abs(e.mount.tilt_deg - true_mount(t).tilt_deg));
    }
  }
  std::printf(
      "a 5 deg/s bias, not learned: tilt off by %.2f deg after 1 s without ground (%.2f before)\n",
      worst, before_gap);
  EXPECT_GT(worst, before_gap + 3.0);
}

}  // namespace
}  // namespace stepguard::ground_tracker_gyro_test
