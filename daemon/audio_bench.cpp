#include "daemon/audio_bench.h"

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "alerts/audio_cue_player.h"
#include "drivers/alsa_playback.h"
#include "pipeline/clock.h"

namespace stepguard {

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
  const Cue order[] = {Cue::kWarning, Cue::kDanger, Cue::kFault, Cue::kNone};
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the stream is running
  for (std::uint64_t i = 0; i < cue_changes; ++i) {
    CueEvent event;
    event.cue = order[i % 4];
    event.distance_m = 1.0;
    player.on_cue(event, monotonic_ns());
    // 230..329 ms apart, so that changes fall at every phase of the device's periods.
    std::this_thread::sleep_for(std::chrono::milliseconds(230 + static_cast<int>((i * 37) % 100)));
  }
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

}  // namespace stepguard
