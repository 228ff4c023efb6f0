// The loss-and-return bookkeeping the live sources share.

#include "drivers/camera_health.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "pipeline/runtime/clock.h"

namespace stepguard::camera_health_test {
namespace {

TEST(CameraHealth, ALossIsToldOnceItsReturnOnceAndTheBackoffDoublesToItsLimit) {
  CaptureStats stats;
  std::vector<CameraEvent> events;
  CameraHealth health(
      0.5, [&](const CameraEvent& e) { events.push_back(e); }, stats);
  EXPECT_FALSE(health.is_lost());
  health.back("/dev/video0");  // streaming from the start: nothing to tell
  EXPECT_TRUE(events.empty());

  // The next attempt is one backoff after the call: between the clock read just before it
  // and the one just after (however long a loaded machine takes over it).
  const auto expect_next_attempt_in = [&](double backoff_s, const std::string& what) {
    const std::int64_t before = monotonic_ns();
    health.retry_later();
    const std::int64_t after = monotonic_ns();
    EXPECT_GE(health.next_attempt_mono_ns(), before + seconds_to_ns(backoff_s) - 1'000) << what;
    EXPECT_LE(health.next_attempt_mono_ns(), after + seconds_to_ns(backoff_s) + 1'000) << what;
  };
  const std::vector<double> expected{0.1, 0.2, 0.4, 0.5, 0.5};
  for (std::size_t attempt = 0; attempt < expected.size(); ++attempt) {
    health.lost("/dev/video1", "no frame for 0.5 s");
    expect_next_attempt_in(expected[attempt], "attempt " + std::to_string(attempt));
  }
  ASSERT_EQ(events.size(), 1U) << "one loss, however many failed attempts";
  EXPECT_TRUE(events[0].lost);
  EXPECT_EQ(events[0].device, "/dev/video1");
  EXPECT_EQ(events[0].reason, "no frame for 0.5 s");
  EXPECT_TRUE(health.is_lost());

  health.back("/dev/video0");
  health.back("/dev/video0");
  ASSERT_EQ(events.size(), 2U);
  EXPECT_FALSE(events[1].lost);
  EXPECT_EQ(stats.losses.load(), 1U);
  EXPECT_EQ(stats.reopens.load(), 1U);
  // A later loss starts from 0.1 s again.
  health.lost("/dev/video0", "capture failed");
  expect_next_attempt_in(0.1, "after the return");
  EXPECT_EQ(events.size(), 3U);
  EXPECT_EQ(stats.losses.load(), 2U);
}

}  // namespace
}  // namespace stepguard::camera_health_test
