// A walk replayed paced through the service with the motors on a real GPIO chip (the
// device VM's gpio_recorder, which logs each line change with its time): the motors must
// follow the labels like the sounds do, and tell an audio device that failed. Skipped
// where there is no chip (STEPGUARD_GPIO_CHIP unset).
#include <fcntl.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "daemon/logger.h"
#include "daemon/service.h"
#include "pipeline/runtime/clock.h"
#include "walk_fixture.h"

namespace stepguard::testing {
namespace {

namespace fs = std::filesystem;

// Replays the curb walk through the service with the centre motor on line 1 of `chip`;
// returns the line's edges (seconds from the start of the run, value) from the recorder's
// kernel log.
std::vector<std::pair<double, int>> centre_motor_edges(const char* chip, bool audio_missing) {
  const fs::path walk = generated_walk("curb-12cm", 640, 480);
  const int kmsg = open("/dev/kmsg", O_RDONLY | O_NONBLOCK);
  EXPECT_GE(kmsg, 0);
  lseek(kmsg, 0, SEEK_END);

  Config config;
  config.source.path = walk.string();
  config.source.realtime = true;
  config.source.keep_every_frame = true;  // the same decisions at any speed of the VM
  config.haptics.chip = chip;
  config.haptics.centre_line = 1;  // the curb is dead ahead: the centre motor
  config.audio.enabled = audio_missing;
  config.audio.device = "stepguard_no_such_pcm";
  config.audio.speak = false;
  // Under the VM's emulation (no KVM) the first frame can take longer than the board's
  // 1 s before "frames stopped" is told, and its fault's buzzes would come before the walk's
  // first cue. Here the motors'
  // order and shape are under test; the fault has its own (ArbiterTest, Walks).
  config.arbiter.fault_after_s = 30.0;
  RunOutputs outputs;
  outputs.haptics = true;
  outputs.audio = audio_missing;
  Logger logger(LogLevel::kWarning);
  block_stop_signals();
  const std::int64_t start_ns = monotonic_ns();
  run_service(config, outputs, logger);

  std::vector<std::pair<double, int>> edges;
  char record[1024];
  for (ssize_t n; (n = read(kmsg, record, sizeof record - 1)) > 0;) {
    record[n] = '\0';
    unsigned line = 0;
    int value = 0;
    long long t = 0;
    const char* at = std::strstr(record, "gpio_recorder: line ");
    if (at != nullptr &&
        std::sscanf(at, "gpio_recorder: line %u = %d at %lld ns", &line, &value, &t) == 3 &&
        line == 1) {
      edges.emplace_back(static_cast<double>(t - start_ns) / 1e9, value);
    }
  }
  close(kmsg);
  for (const auto& [t, v] : edges) {
    std::printf("centre motor %s at %.2f s\n", v ? "on " : "off", t);
  }
  return edges;
}

TEST(HapticWalk, MotorsFollowTheLabelsOfACurbWalk) {
  const char* chip = std::getenv("STEPGUARD_GPIO_CHIP");
  if (chip == nullptr) {
    GTEST_SKIP() << "no GPIO chip here: run in the system-test VM (tests/vm/run_device_vm.sh)";
  }
  const std::vector<std::pair<double, int>> edges = centre_motor_edges(chip, false);
  ASSERT_GE(edges.size(), 2u);
  // The walk: safe until 2.85 s, warning until 3.55 s, danger until 6.55 s, then safe.
  // Setting up the stages happens before the replay's clock starts, and an emulated VM
  // runs the pipeline far slower than the board (frames are dropped, cues come late), so
  // times are counted generously; the order and the shape are what must hold.
  EXPECT_GT(edges.front().first, 2.85 - 0.2) << "the motor ran on the safe floor";
  EXPECT_EQ(edges.front().second, 1);
  // The warning comes first, as pulses (0.1 s on), before the danger's long stretch (a
  // loaded machine wakes the player late, so a pulse is held to under a second).
  ASSERT_EQ(edges[1].second, 0);
  EXPECT_LT(edges[1].first - edges[0].first, 1.0);
  // The danger holds the motor on for the seconds it lasts: a stretch of at least 2 s on.
  double longest_on = 0.0;
  for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
    if (edges[i].second == 1 && edges[i + 1].second == 0) {
      longest_on = std::max(longest_on, edges[i + 1].first - edges[i].first);
    }
  }
  EXPECT_GT(longest_on, 2.0);
  EXPECT_EQ(edges.back().second, 0) << "the motor stops";
}

// An audio device that cannot be opened: the person hears nothing, so the motors say so
// (the audio notice, two 400 ms buzzes 200 ms apart) before the walk's first cue, and
// then tell the curb as before.
TEST(HapticWalk, TheMotorsTellAnAudioDeviceThatFailed) {
  const char* chip = std::getenv("STEPGUARD_GPIO_CHIP");
  if (chip == nullptr) {
    GTEST_SKIP() << "no GPIO chip here: run in the system-test VM (tests/vm/run_device_vm.sh)";
  }
  const std::vector<std::pair<double, int>> edges = centre_motor_edges(chip, true);
  ASSERT_GE(edges.size(), 6u);
  // On, off, on, off: the rhythm's edges, each within 0.3 s of its time (the player
  // thread is woken late on a loaded machine; the rhythm's own test is HapticPattern's).
  EXPECT_EQ(edges[0].second, 1);
  EXPECT_EQ(edges[1].second, 0);
  EXPECT_EQ(edges[2].second, 1);
  EXPECT_EQ(edges[3].second, 0);
  EXPECT_NEAR(edges[1].first - edges[0].first, 0.4, 0.3) << "a long buzz";
  EXPECT_NEAR(edges[2].first - edges[1].first, 0.2, 0.3);
  EXPECT_NEAR(edges[3].first - edges[2].first, 0.4, 0.3) << "and another";
  // Then the curb: a danger's long stretch on.
  double longest_on = 0.0;
  for (std::size_t i = 4; i + 1 < edges.size(); ++i) {
    if (edges[i].second == 1 && edges[i + 1].second == 0) {
      longest_on = std::max(longest_on, edges[i + 1].first - edges[i].first);
    }
  }
  EXPECT_GT(longest_on, 2.0);
  EXPECT_EQ(edges.back().second, 0) << "the motor stops";
}

}  // namespace
}  // namespace stepguard::testing
