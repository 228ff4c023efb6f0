// The loss-and-return bookkeeping the live sources share.

#include "drivers/camera_health.h"

#include <gtest/gtest.h>

#include <vector>

#include "pipeline/clock.h"

namespace stepguard {
namespace {

TEST(CameraHealth, ALossIsToldOnceItsReturnOnceAndTheBackoffDoublesToItsLimit) {
  CaptureStats stats;
  std::vector<CameraEvent> events;
  CameraHealth health(
      0.5, [&](const CameraEvent& e) { events.push_back(e); }, stats);
  EXPECT_FALSE(health.is_lost());
  health.back("/dev/video0");  // streaming from the start: nothing to tell
  EXPECT_TRUE(events.empty());

  std::vector<double> waits_s;
  for (int attempt = 0; attempt < 5; ++attempt) {
    health.lost("/dev/video1", "no frame for 0.5 s");
    const std::int64_t before = monotonic_ns();
    health.retry_later();
    waits_s.push_back(static_cast<double>(health.next_attempt_mono_ns() - before) * 1e-9);
  }
  ASSERT_EQ(events.size(), 1U) << "one loss, however many failed attempts";
  EXPECT_TRUE(events[0].lost);
  EXPECT_EQ(events[0].device, "/dev/video1");
  EXPECT_EQ(events[0].reason, "no frame for 0.5 s");
  EXPECT_TRUE(health.is_lost());
  const std::vector<double> expected{0.1, 0.2, 0.4, 0.5, 0.5};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(waits_s[i], expected[i], 0.01) << "attempt " << i;
  }

  health.back("/dev/video0");
  health.back("/dev/video0");
  ASSERT_EQ(events.size(), 2U);
  EXPECT_FALSE(events[1].lost);
  EXPECT_EQ(stats.losses.load(), 1U);
  EXPECT_EQ(stats.reopens.load(), 1U);
  // A later loss starts from 0.1 s again.
  health.lost("/dev/video0", "capture failed");
  const std::int64_t before = monotonic_ns();
  health.retry_later();
  EXPECT_NEAR(static_cast<double>(health.next_attempt_mono_ns() - before) * 1e-9, 0.1, 0.01);
  EXPECT_EQ(events.size(), 3U);
  EXPECT_EQ(stats.losses.load(), 2U);
}

}  // namespace
}  // namespace stepguard
