#include "daemon/alert_stage.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <utility>
#include <vector>

#include "pipeline/runtime/clock.h"

namespace stepguard::alert_stage_test {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

// What the alert stage hands an output (the players are tested on their own).
class RecordedOutput : public CueOutput {
 public:
  void on_cue(const CueEvent& event, std::int64_t) override { cues.push_back(event.cue); }
  void on_hazard(double, Side) override {}
  void on_notice(Notice notice, std::int64_t now_mono_ns) override {
    notices.emplace_back(notice, now_mono_ns);
  }
  std::vector<Cue> cues;
  std::vector<std::pair<Notice, std::int64_t>> notices;
};

TEST(AlertStage, ADeviceLostIsToldToEveryOutputAndAgainUntilItReturns) {
  ArbiterParams params;
  params.notice_repeat_s = 30.0;
  Logger logger(LogLevel::kError);
  RecordedOutput motors, speaker;
  AlertStage alerts(params, logger, nullptr, nullptr, {&motors, &speaker});
  const std::int64_t t0 = monotonic_ns();
  alerts.on_idle(t0);
  EXPECT_TRUE(motors.notices.empty());

  alerts.set_device_lost(Notice::kImuLost, true);  // as the IMU's thread does
  alerts.on_idle(t0 + kS / 10);
  alerts.on_idle(t0 + 2 * kS);
  alerts.set_device_lost(Notice::kAudioLost, true);
  alerts.on_idle(t0 + 3 * kS);
  alerts.on_idle(t0 + 31 * kS);  // the IMU's repeat is due
  alerts.set_device_lost(Notice::kImuLost, false);
  alerts.set_device_lost(Notice::kAudioLost, false);
  alerts.on_idle(t0 + 70 * kS);

  const std::vector<std::pair<Notice, std::int64_t>> expected = {{Notice::kImuLost, t0 + kS / 10},
                                                                 {Notice::kAudioLost, t0 + 3 * kS},
                                                                 {Notice::kImuLost, t0 + 31 * kS}};
  EXPECT_EQ(motors.notices, expected);
  EXPECT_EQ(speaker.notices, expected);
}

}  // namespace
}  // namespace stepguard::alert_stage_test
