#include "alerts/device_notices.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace stepguard::device_notices_test {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

// One step of a scripted stream: at t_s the IMU and the audio are lost or not; what is told.
struct Step {
  double t_s;
  bool imu_lost;
  bool audio_lost;
  std::vector<Notice> told;
};

void run_script(double repeat_s, const std::vector<Step>& script) {
  DeviceNotices notices(repeat_s);
  for (const Step& step : script) {
    const auto now = static_cast<std::int64_t>(step.t_s * kS);
    notices.set_lost(Notice::kImuLost, step.imu_lost, now);
    notices.set_lost(Notice::kAudioLost, step.audio_lost, now);
    std::vector<Notice> told;
    for (Notice n = notices.due(now); n != Notice::kNone; n = notices.due(now)) {
      told.push_back(n);
    }
    EXPECT_EQ(told, step.told) << "at " << step.t_s << " s";
  }
}

TEST(DeviceNotices, ALossIsToldAtOnceThenEveryRepeatUntilItReturns) {
  run_script(60.0, {
                       {0.0, false, false, {}},
                       {1.0, true, false, {Notice::kImuLost}},  // lost: at once
                       {2.0, true, false, {}},
                       {60.9, true, false, {}},
                       {61.0, true, false, {Notice::kImuLost}},   // a minute on
                       {100.0, false, false, {}},                 // back: nothing
                       {121.0, false, false, {}},                 // and no repeat
                       {130.0, true, false, {Notice::kImuLost}},  // lost again: at once
                   });
}

TEST(DeviceNotices, TwoDevicesAreToldEachOnItsOwnClock) {
  run_script(10.0, {
                       {0.0, true, true, {Notice::kImuLost, Notice::kAudioLost}},
                       {5.0, true, false, {}},
                       {7.0, true, true, {Notice::kAudioLost}},  // the audio again, anew
                       {10.0, true, true, {Notice::kImuLost}},
                       {17.0, true, true, {Notice::kAudioLost}},
                   });
}

TEST(DeviceNotices, RepeatZeroTellsOncePerLoss) {
  run_script(0.0, {
                      {0.0, false, true, {Notice::kAudioLost}},
                      {1.0, false, true, {}},
                      {1000.0, false, true, {}},
                      {1001.0, false, false, {}},
                      {1002.0, false, true, {Notice::kAudioLost}},
                  });
}

TEST(DeviceNotices, ALossReportedTwiceIsToldOnce) {
  // A device reported lost again while already lost (a retry that failed) is one loss:
  // told once, not once per report.
  DeviceNotices notices(60.0);
  notices.set_lost(Notice::kImuLost, true, 0);
  notices.set_lost(Notice::kImuLost, true, 1);
  EXPECT_EQ(notices.due(1), Notice::kImuLost);
  EXPECT_EQ(notices.due(2), Notice::kNone);
  EXPECT_EQ(notices.told(Notice::kImuLost), 1);
  EXPECT_TRUE(notices.lost(Notice::kImuLost));
}

}  // namespace
}  // namespace stepguard::device_notices_test
