// A camera that keeps delivering the same image (issue 25): the frames' change, the detector's
// two rules, and the faults the arbiter raises for a frozen camera and for a rig the
// calibration check cannot vouch for, with the rhythm the motors give the latter.

#include <gtest/gtest.h>

#include <vector>

#include "alerts/arbiter.h"
#include "alerts/haptic_pattern.h"
#include "pipeline/health/frame_change.h"
#include "pipeline/health/frozen_camera_detector.h"

namespace stepguard::frozen_camera_test {
namespace {

constexpr std::int64_t kFrameNs = 50'000'000;  // 20 Hz

TEST(FrameChange, IsTheMeanAbsoluteChangeOnItsGrid) {
  FrameChange change(4);
  cv::Mat image(48, 64, CV_8UC1, cv::Scalar(100));
  EXPECT_EQ(change.update(image), -1.0) << "nothing to compare the first image with";
  EXPECT_EQ(change.update(image), 0.0);
  image.setTo(103);
  EXPECT_DOUBLE_EQ(change.update(image), 3.0);
  cv::Mat other(24, 32, CV_8UC1, cv::Scalar(103));
  EXPECT_EQ(change.update(other), -1.0) << "another size: nothing to compare with";
  EXPECT_EQ(change.update(cv::Mat()), -1.0);
}

// Drives the detector at 20 Hz; returns the first frame told frozen, -1 for none.
int first_frozen(FrozenCameraDetector& detector, const std::vector<double>& changes, bool moving) {
  for (std::size_t i = 0; i < changes.size(); ++i) {
    if (detector.update(static_cast<std::int64_t>(i) * kFrameNs, changes[i], moving)) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

TEST(FrozenCameraDetector, TheSameImageWhileTheRigMovesIsFrozenWithinASecond) {
  FrozenCameraDetector detector(FrozenCameraParams{});  // 0.5 s while moving
  std::vector<double> changes(40, 0.02);                // near-identical: a little noise
  changes[0] = -1.0;
  const int frame = first_frozen(detector, changes, true);
  EXPECT_GE(frame, 10);
  EXPECT_LE(frame, 11);  // 0.5 s of repeats after the first image
  EXPECT_GE(detector.same_for_s(), 0.5);
}

TEST(FrozenCameraDetector, ANearlyUnchangedViewOfAStillRigIsNotFrozen) {
  FrozenCameraDetector detector(FrozenCameraParams{});
  std::vector<double> changes(400, 0.02);  // 20 s standing, the sensor's noise changing it
  EXPECT_EQ(first_frozen(detector, changes, false), -1);
}

TEST(FrozenCameraDetector, ExactlyTheSameImageForLongIsFrozenEvenStill) {
  FrozenCameraDetector detector(FrozenCameraParams{});  // 5 s
  std::vector<double> changes(200, 0.0);
  const int frame = first_frozen(detector, changes, false);
  EXPECT_GE(frame, 99);
  EXPECT_LE(frame, 101);
}

TEST(FrozenCameraDetector, TheFirstChangedFrameClearsIt) {
  FrozenCameraDetector detector(FrozenCameraParams{});
  std::vector<double> changes(30, 0.0);
  ASSERT_GE(first_frozen(detector, changes, true), 0);
  EXPECT_TRUE(detector.update(30 * kFrameNs, 0.0, true));
  EXPECT_FALSE(detector.update(31 * kFrameNs, 4.0, true));
  EXPECT_EQ(detector.same_for_s(), 0.0);
}

TEST(FrozenCameraDetector, MovingTimeMustAddUpWithinOneRunOfRepeats) {
  FrozenCameraDetector detector(FrozenCameraParams{});
  // Repeats for 0.3 s, a changed frame, repeats again for 0.3 s: never 0.5 s in one run.
  for (int i = 0; i < 60; ++i) {
    const double change = i % 7 == 0 ? 3.0 : 0.0;
    EXPECT_FALSE(detector.update(static_cast<std::int64_t>(i) * kFrameNs, change, true))
        << "frame " << i;
  }
}

HazardReport readable(std::int64_t t_ns) {
  HazardReport r;
  r.t_ns = r.t_mono_ns = t_ns;
  r.dropoff.state = DropOffState::kSafe;
  return r;
}

TEST(Arbiter, AFrozenCameraIsAFaultAtOnceAndClearsWhenFramesChangeAgain) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = 0;
  for (int i = 0; i < 5; ++i, t += kFrameNs) {
    arbiter.update(readable(t), t);
  }
  ASSERT_EQ(arbiter.cue(), Cue::kNone);
  HazardReport frozen = readable(t);
  frozen.camera_frozen = true;
  const auto fault = arbiter.update(frozen, t);
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->cue, Cue::kFault);
  EXPECT_EQ(fault->fault, FaultKind::kFrozen);
  t += kFrameNs;
  frozen.t_ns = t;
  EXPECT_FALSE(arbiter.update(frozen, t).has_value()) << "told once";
  int readable_frames = 0;
  while (arbiter.cue() == Cue::kFault && readable_frames < 20) {
    t += kFrameNs;
    arbiter.update(readable(t), t);
    ++readable_frames;
  }
  EXPECT_EQ(arbiter.cue(), Cue::kNone);
  EXPECT_EQ(readable_frames, ArbiterParams{}.confirm_k);
}

TEST(Arbiter, ARigToBeCheckedIsACalibrationFaultOverAnyDanger) {
  Arbiter arbiter(ArbiterParams{});
  std::int64_t t = 0;
  for (int i = 0; i < 5; ++i, t += kFrameNs) {
    HazardReport r = readable(t);
    r.dropoff.state = DropOffState::kDanger;
    arbiter.update(r, t);
  }
  ASSERT_EQ(arbiter.cue(), Cue::kDanger);
  HazardReport r = readable(t);
  r.calibration.state = CalibrationState::kNeedsCheck;
  const auto fault = arbiter.update(r, t);
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->fault, FaultKind::kCalibration);
  EXPECT_EQ(to_string(fault->fault), "calibration");
}

TEST(HapticPattern, CalibrationCheckNeededHasARhythmOfItsOwn) {
  const HapticParams p;
  const PulseRange bands{1.00, 1.69};
  const std::uint8_t fitted = kLeftMotor | kRightMotor;
  HapticCommand fault{Cue::kFault, Side::kNone, -1.0, 0};
  fault.fault = FaultKind::kCalibration;
  HapticCommand camera = fault;
  camera.fault = FaultKind::kCamera;
  constexpr std::int64_t kMs = 1'000'000;
  std::vector<std::uint8_t> on;
  int differ = 0;
  for (std::int64_t t = 0; t < 1420 * kMs; t += 10 * kMs) {
    on.push_back(motor_state(p, bands, fitted, fault, t).on);
    differ += on.back() != motor_state(p, bands, fitted, camera, t).on;
  }
  // Long (400 ms), short, short (80 ms, 80 ms apart), then 700 ms still.
  EXPECT_EQ(on[0], fitted);
  EXPECT_EQ(on[39], fitted);
  EXPECT_EQ(on[41], 0);
  EXPECT_EQ(on[49], fitted);
  EXPECT_EQ(on[57], 0);
  EXPECT_EQ(on[65], fitted);
  EXPECT_EQ(on[73], 0);
  EXPECT_EQ(on[141], 0);
  EXPECT_EQ(motor_state(p, bands, fitted, fault, 1420 * kMs).on, fitted) << "and again";
  EXPECT_GT(differ, 20) << "felt apart from the other faults";
}

}  // namespace
}  // namespace stepguard::frozen_camera_test
