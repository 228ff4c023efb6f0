#include "daemon/tools/output_bench.h"

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "alerts/audio_cue_player.h"
#include "alerts/haptic_player.h"
#include "drivers/alsa_playback.h"
#include "drivers/gpiod_motor_lines.h"
#include "pipeline/runtime/clock.h"

namespace stepguard {

namespace {

// Plays cue changes on an output: warning, danger, fault, obstacle, none in turn, 230..329 ms
// apart, so that changes fall at every phase of a device's periods and a pattern's cycle.
void play_cue_changes(CueOutput& output, std::uint64_t cue_changes, double distance_m) {
  const Cue order[] = {Cue::kWarning, Cue::kDanger, Cue::kFault, Cue::kObstacle, Cue::kNone};
  for (std::uint64_t i = 0; i < cue_changes; ++i) {
    CueEvent event;
    event.cue = order[i % 5];
    event.distance_m = distance_m;
    output.on_cue(event, monotonic_ns());
    std::this_thread::sleep_for(std::chrono::milliseconds(230 + static_cast<int>((i * 37) % 100)));
  }
}

}  // namespace

int run_audio_bench(const Config& config, std::uint64_t cue_changes) {
  const AudioParams& params = config.audio;
  AlsaPlayback playback(params.device, params.sample_rate_hz, params.period_ms);
  std::string failure;
  // Phrases are left out: the delay to the first sample does not depend on what follows.
  AudioCuePlayer player(params, playback, {}, [&failure](std::string_view message, bool working) {
    if (!working && failure.empty()) {
      failure = std::string(message);
    }
  });
  player.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the stream is running
  play_cue_changes(player, cue_changes, 1.0);
  player.stop();
  if (!failure.empty()) {
    std::fprintf(stderr, "stepguard bench: %s\n", failure.c_str());
    return 1;
  }
  const LatencySummary s = player.latency();
  std::printf(
      "audio: %llu cue changes into %s at %d Hz, %d ms periods: cue to first sample out "
      "median %.2f ms, p99 %.2f ms, max %.2f ms (%llu measured)\n",
      static_cast<unsigned long long>(cue_changes), params.device.c_str(), params.sample_rate_hz,
      params.period_ms, s.median_ms, s.p99_ms, s.max_ms, static_cast<unsigned long long>(s.count));
  return 0;
}

int run_haptic_bench(const Config& config, std::uint64_t cue_changes) {
  std::unique_ptr<GpiodMotorLines> lines;
  try {
    lines = std::make_unique<GpiodMotorLines>(config.haptics);
  } catch (const GpioError& e) {
    std::fprintf(stderr, "stepguard bench: %s\n", e.what());
    return 1;
  }
  std::string failure;
  HapticPlayer player(
      config.haptics,
      PulseRange{config.dropoff.danger_distance_m, config.dropoff.warning_distance_m, 0.5,
                 config.arbiter.obstacle_distance_m},
      *lines, [&failure](std::string_view message) {
        if (failure.empty()) {
          failure = std::string(message);
        }
      });
  player.start();
  play_cue_changes(player, cue_changes, 1.2);
  player.stop();
  if (!failure.empty()) {
    std::fprintf(stderr, "stepguard bench: %s\n", failure.c_str());
    return 1;
  }
  const LatencySummary s = player.latency();
  std::printf(
      "haptics: %llu cue changes on %s (%s priority): cue to first motor edge median %.3f ms, "
      "p99 %.3f ms, max %.3f ms (%llu measured)\n",
      static_cast<unsigned long long>(cue_changes), config.haptics.chip.c_str(),
      player.realtime() ? "SCHED_FIFO" : "normal", s.median_ms, s.p99_ms, s.max_ms,
      static_cast<unsigned long long>(s.count));
  return 0;
}

}  // namespace stepguard
