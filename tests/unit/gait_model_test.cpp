#include "pipeline/ground/gait_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace stepguard::gait_model_test {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// A walker's camera: pitch at twice the stride frequency, roll at it (eq. 1 with the
// paper's coupling), plus sensor noise.
struct Walker {
  double stride_hz = 0.9;
  double pitch_amplitude_deg = 3.0, pitch_offset_deg = 38.0, pitch_phase = 0.3;
  double roll_amplitude_deg = 2.0, roll_offset_deg = 0.5;
  Attitude at(double t) const {
    return {pitch_offset_deg +
                pitch_amplitude_deg * std::cos(2.0 * kTwoPi * stride_hz * t + pitch_phase),
            roll_offset_deg + roll_amplitude_deg * std::cos(kTwoPi * stride_hz * t)};
  }
};

std::int64_t ns(double t) {
  return static_cast<std::int64_t>(std::llround(t * 1e9));
}

TEST(GaitModel, LocksOnToAWalkAndPredictsAQuarterSecondAhead) {
  const Walker walker;
  GaitModel model{GaitParams{}};
  std::mt19937 random(1);
  std::normal_distribution<double> noise(0.0, 0.2);
  double model_error = 0.0, hold_error = 0.0;
  int n = 0;
  double locked_at = -1.0;
  for (double t = 0.0; t < 20.0; t += 0.05) {
    Attitude a = walker.at(t);
    a.pitch_deg += noise(random), a.roll_deg += noise(random);
    model.add(ns(t), a);
    if (model.state() == GaitState::kWalking && locked_at < 0.0) {
      locked_at = t;
    }
    if (t > 8.0) {
      const auto predicted = model.predict(ns(t + 0.25));
      ASSERT_TRUE(predicted.has_value()) << t;
      const Attitude truth = walker.at(t + 0.25);
      model_error += std::pow(predicted->pitch_deg - truth.pitch_deg, 2);
      hold_error += std::pow(a.pitch_deg - truth.pitch_deg, 2);
      ++n;
    }
  }
  model_error = std::sqrt(model_error / n), hold_error = std::sqrt(hold_error / n);
  std::printf("locked after %.2f s; pitch 0.25 s ahead: model %.2f deg, hold %.2f deg RMS\n",
              locked_at, model_error, hold_error);
  EXPECT_GT(locked_at, 0.0);
  EXPECT_LT(locked_at, 4.5);  // a few strides
  EXPECT_NEAR(model.rhythm().roll_frequency_hz, walker.stride_hz, 0.01);
  EXPECT_NEAR(model.rhythm().pitch_amplitude_deg, walker.pitch_amplitude_deg, 0.3);
  EXPECT_NEAR(model.rhythm().roll_amplitude_deg, walker.roll_amplitude_deg, 0.3);
  EXPECT_NEAR(model.rhythm().pitch_offset_deg, walker.pitch_offset_deg, 0.2);
  EXPECT_LT(model_error, 0.5);
  EXPECT_GT(hold_error, 4.0 * model_error);
}

TEST(GaitModel, FollowsACadenceChange) {
  GaitModel model{GaitParams{}};
  Walker walker;
  double phase = 0.0;  // integrated so that the signal stays continuous
  for (double t = 0.0; t < 16.0; t += 0.05) {
    walker.stride_hz = t < 8.0 ? 0.8 : 1.1;
    phase += kTwoPi * walker.stride_hz * 0.05;
    model.add(ns(t), {38.0 + 3.0 * std::cos(2.0 * phase), 2.0 * std::cos(phase)});
  }
  EXPECT_EQ(model.state(), GaitState::kWalking);
  EXPECT_NEAR(model.rhythm().roll_frequency_hz, 1.1, 0.03);
}

TEST(GaitModel, StandingStillIsToldWithinASecond) {
  GaitModel model{GaitParams{}};
  const Walker walker;
  std::mt19937 random(2);
  std::normal_distribution<double> noise(0.0, 0.05);
  double t = 0.0;
  for (; t < 8.0; t += 0.05) {
    model.add(ns(t), walker.at(t));
  }
  ASSERT_EQ(model.state(), GaitState::kWalking);
  const double stop = t;
  double still_at = -1.0;
  for (; t < 12.0; t += 0.05) {
    model.add(ns(t), {38.0 + noise(random), 0.5 + noise(random)});
    if (model.state() == GaitState::kStill && still_at < 0.0) {
      still_at = t;
    }
  }
  EXPECT_GT(still_at, stop);
  EXPECT_LT(still_at - stop, 1.1);
  EXPECT_FALSE(model.predict(ns(t)).has_value()) << "no rhythm is predicted while standing";
}

TEST(GaitModel, MotionWithoutRhythmIsNotWalking) {
  GaitModel model{GaitParams{}};
  std::mt19937 random(3);
  std::normal_distribution<double> noise(0.0, 2.0);
  for (double t = 0.0; t < 10.0; t += 0.05) {
    model.add(ns(t), {38.0 + noise(random), noise(random)});
  }
  EXPECT_EQ(model.state(), GaitState::kUnsteady);
  EXPECT_FALSE(model.predict(ns(10.0)).has_value());
}

TEST(GaitModel, NothingIsToldBeforeASecondOfMotion) {
  GaitModel model{GaitParams{}};
  const Walker walker;
  for (double t = 0.0; t < 0.5; t += 0.05) {
    model.add(ns(t), walker.at(t));
  }
  EXPECT_EQ(model.state(), GaitState::kUnknown);
  model.add(ns(0.2), walker.at(0.2));  // older than the last: ignored
  EXPECT_EQ(model.state(), GaitState::kUnknown);
}

}  // namespace
}  // namespace stepguard::gait_model_test
