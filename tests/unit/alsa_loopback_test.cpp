// Cue sounds through a real sound card: the kernel's snd-aloop, in the system-test VM
// (tests/vm/run_device_vm.sh loads it). What the player writes to the loopback's playback
// side is captured from its other side, so the delay from a hazard report to its first
// sound is measured on the card's own clock, buffer included. Skipped where there is no loopback
// card (STEPGUARD_ALSA_LOOPBACK unset).
#include <alsa/asoundlib.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

#include "alerts/audio_cue_player.h"
#include "daemon/alert_stage.h"
#include "drivers/alsa_playback.h"
#include "pipeline/runtime/clock.h"

namespace stepguard::alsa_loopback_test {
namespace {

constexpr int kLoopbackRate = 22050;

TEST(AlsaLoopback, ReportToFirstSoundOnARealCard) {
  const char* card = std::getenv("STEPGUARD_ALSA_LOOPBACK");
  if (card == nullptr) {
    GTEST_SKIP() << "no loopback card here: run in the system-test VM (tests/vm/run_device_vm.sh)";
  }
  const std::string playback_device = std::string("hw:") + card + ",0,0";
  const std::string capture_device = std::string("hw:") + card + ",1,0";
  snd_pcm_t* capture = nullptr;
  ASSERT_EQ(snd_pcm_open(&capture, capture_device.c_str(), SND_PCM_STREAM_CAPTURE, 0), 0);
  ASSERT_EQ(snd_pcm_set_params(capture, SND_PCM_FORMAT_S16_LE, SND_PCM_ACCESS_RW_INTERLEAVED, 2,
                               kLoopbackRate, 0, 40000),
            0);
  // snd_pcm_set_params leaves the start threshold at the whole buffer, which reads of 5 ms
  // never reach: start the capture by hand.
  ASSERT_EQ(snd_pcm_start(capture), 0);
  // Capture: the monotonic time at which each loud run of samples began.
  std::atomic<bool> capturing{true};
  std::mutex mutex;
  std::vector<std::int64_t> onsets_ns;
  std::int64_t frames_read = 0, read_errors = 0;
  int first_error = 0;
  int peak = 0;
  std::thread reader([&] {
    std::vector<std::int16_t> chunk(2 * 110);  // 5 ms
    bool loud = false;
    std::int64_t quiet_frames = 0;
    while (capturing) {
      const snd_pcm_sframes_t n = snd_pcm_readi(capture, chunk.data(), 110);
      if (n < 0) {
        first_error = read_errors++ == 0 ? static_cast<int>(n) : first_error;
        snd_pcm_recover(capture, static_cast<int>(n), 1);  // an overrun: prepared again,
        snd_pcm_start(capture);                            // and started again
        continue;
      }
      frames_read += n;
      snd_pcm_sframes_t delay = 0;
      snd_pcm_delay(capture, &delay);  // frames captured but not yet read
      const std::int64_t now = monotonic_ns();
      for (snd_pcm_sframes_t i = 0; i < n; ++i) {
        const int v = std::abs(chunk[static_cast<std::size_t>(2 * i)]);
        peak = std::max(peak, v);
        const bool sound = v > 300;
        if (sound && !loud) {
          const std::int64_t behind = (n - i) + delay;  // frames captured after this one
          std::lock_guard lock(mutex);
          onsets_ns.push_back(now - behind * 1'000'000'000 / kLoopbackRate);
        }
        quiet_frames = sound ? 0 : quiet_frames + 1;
        loud = sound || (loud && quiet_frames < kLoopbackRate / 20);
      }
    }
  });

  AudioParams params;
  params.speak = false;
  params.warning_repeat_s = 5.0;  // one beep per cue
  AlsaPlayback playback(playback_device, kLoopbackRate, params.period_ms);
  std::string failure;
  AudioCuePlayer player(params, playback, {}, [&](std::string_view m, bool working) {
    if (!working) {
      failure = std::string(m);
    }
  });
  // From the hazard report in: the alert stage decides on every report (1 of 1, no hold),
  // so each report below changes the cue, and what is measured is the way from a report to
  // the ear, not the confirmation the arbiter's tests cover.
  ArbiterParams every_report;
  every_report.confirm_k = every_report.confirm_n = every_report.release_m = 1;
  every_report.hold_s = 0.0;
  Logger logger(LogLevel::kError);
  AlertStage alerts(every_report, logger, nullptr, nullptr, {&player});
  player.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::vector<std::int64_t> cues_ns;
  HazardReport report;
  report.valid_depth_share = 0.9;
  report.dropoff.distance_m = 1.5;
  constexpr int kReports = 80;
  for (int i = 0; i < kReports; ++i) {
    report.dropoff.state = i % 2 == 0 ? DropOffState::kWarning : DropOffState::kSafe;
    ++report.frame_index;
    const std::int64_t t = monotonic_ns();
    report.t_ns = report.t_mono_ns = t;
    alerts.on_report(report);
    if (report.dropoff.state == DropOffState::kWarning) {
      cues_ns.push_back(t);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(230 + (i * 37) % 100));
  }
  EXPECT_EQ(alerts.cue_changes(), static_cast<std::uint64_t>(kReports));
  player.stop();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  capturing = false;
  reader.join();
  snd_pcm_close(capture);
  ASSERT_TRUE(failure.empty()) << failure;
  std::printf("captured %lld frames (%.1f s), %lld read errors (first: %s), peak %d, %zu onsets\n",
              static_cast<long long>(frames_read), static_cast<double>(frames_read) / kLoopbackRate,
              static_cast<long long>(read_errors), first_error ? snd_strerror(first_error) : "-",
              peak, onsets_ns.size());

  std::vector<double> delays_ms;
  std::lock_guard lock(mutex);
  for (const std::int64_t cue : cues_ns) {
    const auto onset = std::find_if(onsets_ns.begin(), onsets_ns.end(),
                                    [&](std::int64_t t) { return t >= cue - 5'000'000; });
    ASSERT_NE(onset, onsets_ns.end()) << "a cue was never heard";
    delays_ms.push_back(static_cast<double>(*onset - cue) / 1e6);
  }
  std::sort(delays_ms.begin(), delays_ms.end());
  const std::size_t p99 = std::min(delays_ms.size() - 1, (99 * delays_ms.size() + 99) / 100 - 1);
  std::printf(
      "report to first sound on the card (%s, %d ms periods): median %.1f ms, p99 %.1f ms, "
      "max %.1f ms over %zu cues\n",
      playback_device.c_str(), params.period_ms, delays_ms[delays_ms.size() / 2], delays_ms[p99],
      delays_ms.back(), delays_ms.size());
  EXPECT_EQ(delays_ms.size(), static_cast<std::size_t>(kReports / 2));
  // The figures are measures; the bound is ten times what they are unloaded (a player
  // woken late on a loaded VM delays the sound, a broken path loses it).
  EXPECT_LT(delays_ms[delays_ms.size() / 2], 2000.0);
}

}  // namespace
}  // namespace stepguard::alsa_loopback_test
