// Cue sounds through real ALSA: each test writes an ALSA configuration holding a "file"
// PCM (into a raw file, over the "null" PCM) and points ALSA_CONFIG_PATH at it, plays,
// and reads the samples back.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <numbers>
#include <span>
#include <thread>
#include <utility>
#include <vector>

#include "alerts/audio_cue_player.h"
#include "alerts/tone.h"
#include "alsa_file_fixture.h"
#include "drivers/alsa_playback.h"
#include "drivers/speech_synth.h"
#include "pipeline/runtime/clock.h"
#include "tests/support/eventually.h"

namespace stepguard::audio_test {
namespace {

using testing::AlsaFile;
using testing::cue;
using testing::frequency_hz;
using testing::kRate;
using testing::rms;
using testing::sounds;
namespace fs = std::filesystem;

// Frames of one period of the player's (AudioParams::period_ms), the unit it writes in.
const std::size_t kPeriodFrames =
    static_cast<std::size_t>(std::lround(AudioParams{}.period_ms / 1000.0 * kRate));
// A cue or notice told "at once" starts within this many frames of its mark: the write
// after a mark may still be one the player chose before it, a notice waits for the period
// that ends the cue before it, and a tone's ramp starts below the floor of sounds().
const std::size_t kAtOnceFrames = 4 * kPeriodFrames;

// Forwards to the ALSA device and lets the test thread mark where in the stream an event
// came. A player that wakes late (a loaded machine) restarts its clock and writes nothing
// for the time it slept, so positions in the file fall behind the wall clock; they never
// move against these marks. (The file plugin keeps every frame written, discarded or not.)
class MarkedOutput : public PcmOutput {
 public:
  explicit MarkedOutput(PcmOutput& device) : device_(device) {}
  void write(std::span<const std::int16_t> stereo) override {
    std::lock_guard lock(mutex_);
    device_.write(stereo);
    frames_ += stereo.size() / 2;
  }
  void discard() override {
    std::lock_guard lock(mutex_);
    device_.discard();
  }
  std::int64_t queued_frames() override {
    std::lock_guard lock(mutex_);
    return device_.queued_frames();
  }
  void reopen() override {
    std::lock_guard lock(mutex_);
    device_.reopen();
  }
  // Runs `tell` (an on_cue, an on_notice) between two writes; returns the frame the next
  // write starts at. That write may be one the player chose before the event (it takes
  // the event at its next turn); every later one follows it.
  template <typename Tell>
  std::size_t mark(Tell&& tell) {
    std::lock_guard lock(mutex_);
    tell();
    return frames_;
  }

 private:
  std::mutex mutex_;
  PcmOutput& device_;
  std::size_t frames_ = 0;
};

using testing::eventually;

// The first of `runs` starting at or after `frame`, or runs.end().
auto first_from(const std::vector<std::pair<std::size_t, std::size_t>>& runs, std::size_t frame) {
  return std::find_if(runs.begin(), runs.end(), [&](const auto& r) { return r.first >= frame; });
}

TEST(Tone, HasItsPitchNoClickAndItsPan) {
  Tone tone;
  tone.frequency_hz = 1000.0;
  tone.duration_s = 0.1;
  tone.amplitude = 0.5;
  tone.pan = -1.0;
  std::vector<std::int16_t> out(2 * tone_frames(tone, kRate));
  ASSERT_EQ(render_tone(tone, kRate, out), 2205u);
  EXPECT_NEAR(frequency_hz(out, 0, 2205, 0), 1000.0, 15.0);
  int peak = 0;
  for (std::size_t i = 0; i < out.size(); i += 2) {
    peak = std::max(peak, std::abs(static_cast<int>(out[i])));
    EXPECT_EQ(out[i + 1], 0) << "left only";
  }
  EXPECT_LE(peak, 16384);
  EXPECT_GT(peak, 16000);
  // The raised-cosine ramps start and end at silence.
  EXPECT_LT(std::abs(out[0]) + std::abs(out[2]) + std::abs(out[2 * 2204]), 200);
  const PanGains centre = pan_gains(0.0);
  EXPECT_NEAR(centre.left, centre.right, 1e-12);
  EXPECT_NEAR(centre.left * centre.left + centre.right * centre.right, 1.0, 1e-12);
}

TEST(Tone, PitchRisesAsTheHazardNears) {
  const AudioParams p;
  EXPECT_DOUBLE_EQ(beep_pitch_hz(p, -1.0), p.far_tone_hz);
  EXPECT_DOUBLE_EQ(beep_pitch_hz(p, 5.0), p.far_tone_hz);
  EXPECT_DOUBLE_EQ(beep_pitch_hz(p, 0.0), p.near_tone_hz);
  EXPECT_LT(beep_pitch_hz(p, 1.5), beep_pitch_hz(p, 0.5));
}

TEST_F(AlsaFile, PlaybackWritesEverySampleThroughAlsa) {
  Tone tone;
  tone.duration_s = 0.5;
  std::vector<std::int16_t> out(2 * tone_frames(tone, kRate));
  render_tone(tone, kRate, out);
  {
    AlsaPlayback playback("stepguard_test", kRate, 10);
    playback.reopen();
    playback.write(out);
  }  // closing drains into the file
  EXPECT_EQ(played(), out);
}

TEST_F(AlsaFile, AMissingDeviceIsAnErrorNamingIt) {
  AlsaPlayback playback("stepguard_no_such_pcm", kRate, 10);
  try {
    playback.reopen();
    FAIL() << "opened a device that does not exist";
  } catch (const AudioError& e) {
    EXPECT_NE(std::string(e.what()).find("audio device stepguard_no_such_pcm: cannot open"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(playback.write(std::vector<std::int16_t>(2)), AudioError);
}

TEST_F(AlsaFile, DangerBeepsRepeatAtTheirPitchInTheEarOfTheirSide) {
  AudioParams params;
  params.speak = false;
  params.danger_repeat_s = 0.25;
  std::vector<std::string> device_reports;
  LatencySummary latency;
  std::int64_t t_cue_ns = 0, t_end_ns = 0;
  {
    AlsaPlayback playback("stepguard_test", kRate, params.period_ms);
    AudioCuePlayer player(params, playback, {},
                          [&](std::string_view m, bool) { device_reports.emplace_back(m); });
    player.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    t_cue_ns = monotonic_ns();
    player.on_cue(cue(Cue::kDanger, 0.5, Side::kLeft), t_cue_ns);
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
    player.stop();
    t_end_ns = monotonic_ns();
    latency = player.latency();
  }
  EXPECT_TRUE(device_reports.empty());

  const std::vector<std::int16_t> samples = played();
  const auto runs = sounds(samples);
  ASSERT_GE(runs.size(), 4u) << "beeps every 0.25 s for 1.2 s";
  // Repeats are spaced on the player's stream clock, which never runs ahead of the wall by
  // more than its two periods of lead: no more beeps than the time allows.
  const double played_s = static_cast<double>(t_end_ns - t_cue_ns) / 1e9;
  EXPECT_LE(static_cast<double>(runs.size()), 1.0 + (played_s + 0.03) / 0.25) << "too fast";
  for (std::size_t k = 0; k + 1 < runs.size(); ++k) {
    const double spacing_s = static_cast<double>(runs[k + 1].first - runs[k].first) / kRate;
    // A player woken late skips the silence it slept through, so in the file a spacing
    // can only come out shorter than 0.25 s (and a period longer, rounded up to periods).
    EXPECT_LE(spacing_s, 0.25 + static_cast<double>(kPeriodFrames + 20) / kRate) << "beep " << k;
    const double length_s = static_cast<double>(runs[k].second - runs[k].first) / kRate;
    EXPECT_NEAR(length_s, params.beep_s, 0.01);
    EXPECT_NEAR(frequency_hz(samples, runs[k].first, runs[k].second, 0), beep_pitch_hz(params, 0.5),
                0.03 * beep_pitch_hz(params, 0.5));
    // Panned left (pan -0.8): the left ear hears it about 6.3 times louder.
    const double left = rms(samples, runs[k].first, runs[k].second, 0);
    const double right = rms(samples, runs[k].first, runs[k].second, 1);
    const PanGains g = pan_gains(-0.8);
    EXPECT_NEAR(left / right, g.left / g.right, 0.05 * g.left / g.right);
  }
  int peak = 0;
  for (const std::int16_t s : samples) {
    peak = std::max(peak, std::abs(static_cast<int>(s)));
  }
  EXPECT_LE(peak, static_cast<int>(params.volume * 32767.0) + 1) << "no clipping, at the volume";
  EXPECT_GT(peak, static_cast<int>(0.6 * params.volume * 32767.0));
  EXPECT_EQ(latency.count, 1u);
}

TEST_F(AlsaFile, StandingStillSilencesTheRepeatsAndMovingBringsThemBackAtOnce) {
  AudioParams params;
  params.speak = false;
  params.danger_repeat_s = 0.25;
  std::size_t quiet_at = 0, moving_at = 0;  // frames of the stream at the changes
  {
    AlsaPlayback playback("stepguard_test", kRate, params.period_ms);
    MarkedOutput output(playback);
    AudioCuePlayer player(params, output, {}, [](std::string_view, bool) {});
    player.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    CueEvent danger = cue(Cue::kDanger, 0.6, Side::kCentre);
    player.on_cue(danger, monotonic_ns());
    std::this_thread::sleep_for(std::chrono::milliseconds(700));  // beeps at 0, 0.25, 0.5 s
    CueEvent quiet = danger;
    quiet.previous = Cue::kDanger;
    quiet.quiet = true;
    quiet_at = output.mark([&] { player.on_cue(quiet, monotonic_ns()); });
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // silence
    CueEvent moving = quiet;
    moving.quiet = false;
    moving_at = output.mark([&] { player.on_cue(moving, monotonic_ns()); });
    std::this_thread::sleep_for(std::chrono::milliseconds(600));  // beeps at once, then 0.25 s on
    player.stop();
  }

  const auto runs = sounds(played());
  // Counted against the marks, not the clock: a late player shifts sounds in the file.
  // A beep may still start in the one write after the quiet mark (chosen before it).
  int before = 0, during = 0, after = 0;
  for (const auto& run : runs) {
    before += run.first < quiet_at;
    during += run.first >= quiet_at + kPeriodFrames && run.first < moving_at;
    after += run.first >= moving_at;
  }
  EXPECT_GE(before, 2) << "the danger repeats";
  EXPECT_EQ(during, 0) << "a danger held quietly is not repeated";
  EXPECT_GE(after, 2) << "moving again brings the beeps back";
  const auto first_after = first_from(runs, moving_at);
  ASSERT_NE(first_after, runs.end());
  EXPECT_LT(first_after->first - moving_at, kAtOnceFrames) << "at once";
}

TEST_F(AlsaFile, AFaultCutsOffAPhraseAndIsToldAgainUntilItClears) {
  AudioParams params;
  params.fault_repeat_s = 1.0;
  // A long phrase: the fault must cut in well before it would have ended.
  CuePhrases phrases;
  Tone long_tone;
  long_tone.frequency_hz = 300.0;
  long_tone.duration_s = 2.0;
  phrases.danger.resize(tone_frames(long_tone, kRate));
  std::vector<std::int16_t> stereo(2 * phrases.danger.size());
  render_tone(long_tone, kRate, stereo);
  for (std::size_t i = 0; i < phrases.danger.size(); ++i) {
    phrases.danger[i] = stereo[2 * i];
  }
  std::size_t fault_at = 0, clear_at = 0;  // frames of the stream at the changes
  std::int64_t t_fault_ns = 0, t_clear_ns = 0;
  {
    AlsaPlayback playback("stepguard_test", kRate, params.period_ms);
    MarkedOutput output(playback);
    AudioCuePlayer player(params, output, phrases, [](std::string_view, bool) {});
    player.start();
    player.on_cue(cue(Cue::kDanger, 0.8), monotonic_ns());
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    t_fault_ns = monotonic_ns();
    fault_at = output.mark([&] { player.on_cue(cue(Cue::kFault), monotonic_ns()); });
    std::this_thread::sleep_for(std::chrono::milliseconds(2600));
    clear_at = output.mark([&] { player.on_cue(cue(Cue::kNone), monotonic_ns()); });
    t_clear_ns = monotonic_ns();
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
    player.stop();
  }

  const std::vector<std::int16_t> samples = played();
  const auto runs = sounds(samples);
  ASSERT_GE(runs.size(), 3u);
  // The phrase (300 Hz) was cut: the first sound runs into the fault's falling two-tone at
  // 880 then 440 Hz where the fault came, long before the phrase's 2 s were over.
  const std::size_t first = runs[0].first;
  EXPECT_NEAR(frequency_hz(samples, first, first + 2000, 0), 300.0, 10.0);
  std::size_t fault_start = first;
  while (fault_start < runs[0].second &&
         frequency_hz(samples, fault_start, fault_start + 400, 0) < 600.0) {
    fault_start += 100;
  }
  EXPECT_LT(fault_start, first + phrases.danger.size()) << "the phrase was not cut";
  // (The 400-frame window reads 880 Hz a little before the tone starts.)
  EXPECT_GE(fault_start + 400, fault_at) << "cut before the fault came";
  EXPECT_LT(fault_start, fault_at + kAtOnceFrames) << "the fault cuts in at once";
  // Told at once and again every second until it cleared: at least at 0, 1 and 2 s of
  // its 2.6 s, and no more often than the time between the changes allows.
  int fault_sounds = 0;
  for (const auto& [from, to] : runs) {
    const std::size_t start = from == first ? fault_start : from;
    if (start < clear_at + kPeriodFrames && to - start > 2000 &&
        std::abs(frequency_hz(samples, start + 300, start + 2800, 0) - 880.0) < 30.0) {
      ++fault_sounds;
    }
  }
  EXPECT_GE(fault_sounds, 3);
  const double fault_s = static_cast<double>(t_clear_ns - t_fault_ns) / 1e9;
  EXPECT_LE(static_cast<double>(fault_sounds), 1.0 + (fault_s + 0.03) / params.fault_repeat_s);
  // Once cleared, silence: what was sounding stops within the write after the mark.
  EXPECT_LE(runs.back().second, clear_at + kPeriodFrames) << "sound after the fault cleared";
  EXPECT_GT(samples.size() / 2, clear_at + 10 * kPeriodFrames) << "the player played on";
}

// A phrase stand-in: a mono tone, so the test can tell which phrase was played by its pitch.
std::vector<std::int16_t> tone_phrase(double frequency_hz, double duration_s) {
  Tone tone;
  tone.frequency_hz = frequency_hz;
  tone.duration_s = duration_s;
  std::vector<std::int16_t> stereo(2 * tone_frames(tone, kRate));
  render_tone(tone, kRate, stereo);
  std::vector<std::int16_t> mono(stereo.size() / 2);
  for (std::size_t i = 0; i < mono.size(); ++i) {
    mono[i] = stereo[2 * i];
  }
  return mono;
}

TEST_F(AlsaFile, EachFaultIsToldByItsOwnPhraseAndAChangeOfKindAtOnce) {
  AudioParams params;
  params.fault_repeat_s = 10.0;  // no repeats inside the test
  CuePhrases phrases;
  phrases.fault = tone_phrase(500.0, 0.4);  // the cameras are gone
  phrases.blind = tone_phrase(650.0, 0.4);  // cannot see
  phrases.dark = tone_phrase(750.0, 0.4);   // too dark
  // (no stall phrase: a stall says the camera fault's)
  auto fault = [](FaultKind kind, Cue previous) {
    CueEvent e;
    e.cue = Cue::kFault;
    e.previous = previous;
    e.fault = kind;
    return e;
  };
  {
    AlsaPlayback playback("stepguard_test", kRate, params.period_ms);
    AudioCuePlayer player(params, playback, phrases, [](std::string_view, bool) {});
    player.start();
    player.on_cue(fault(FaultKind::kTooDark, Cue::kNone), monotonic_ns());
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
    // Still a fault, now the cameras': told anew, not held as the same cue.
    player.on_cue(fault(FaultKind::kCamera, Cue::kFault), monotonic_ns());
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
    player.on_cue(fault(FaultKind::kStalled, Cue::kFault), monotonic_ns());
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
    player.on_cue(fault(FaultKind::kCannotSee, Cue::kFault), monotonic_ns());
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
    player.stop();
  }
  const std::vector<std::int16_t> samples = played();
  const auto runs = sounds(samples);
  ASSERT_EQ(runs.size(), 4u);
  // Each: the falling two-tone (0.3 s), then the phrase of its kind.
  const double expected_hz[] = {750.0, 500.0, 500.0, 650.0};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::size_t tones_end = runs[i].first + static_cast<std::size_t>(0.3 * kRate);
    EXPECT_NEAR(frequency_hz(samples, runs[i].first + 300, runs[i].first + 3000, 0), 880.0, 30.0)
        << "sound " << i;
    EXPECT_NEAR(frequency_hz(samples, tones_end + 500, tones_end + 6000, 0), expected_hz[i], 15.0)
        << "sound " << i;
  }
}

TEST_F(AlsaFile, ADangerBackSoonIsNotAnnouncedAgain) {
  AudioParams params;
  params.phrase_cooldown_s = 5.0;
  CuePhrases phrases;
  phrases.danger.assign(static_cast<std::size_t>(0.5 * kRate), 0);
  for (std::size_t i = 0; i < phrases.danger.size(); ++i) {
    phrases.danger[i] = static_cast<std::int16_t>(i % 50 < 25 ? 8000 : -8000);  // 441 Hz
  }
  std::vector<std::size_t> marks;  // frames of the stream at each change
  {
    AlsaPlayback playback("stepguard_test", kRate, params.period_ms);
    MarkedOutput output(playback);
    AudioCuePlayer player(params, output, phrases, [](std::string_view, bool) {});
    player.start();
    for (const Cue c : {Cue::kDanger, Cue::kNone, Cue::kDanger}) {
      marks.push_back(output.mark([&] { player.on_cue(cue(c, 0.5), monotonic_ns()); }));
      std::this_thread::sleep_for(std::chrono::milliseconds(c == Cue::kNone ? 200 : 800));
    }
    player.stop();
  }
  const std::vector<std::int16_t> samples = played();
  const auto runs = sounds(samples);
  // The phrase is told by its pitch (441 Hz; the beeps at 0.5 m are 1200 Hz) and length.
  const auto is_phrase = [&](const std::pair<std::size_t, std::size_t>& run) {
    return static_cast<double>(run.second - run.first) / kRate > 0.4 &&
           std::abs(frequency_hz(samples, run.first, run.first + kRate / 10, 0) - 441.0) < 20.0;
  };
  const int phrases_heard = static_cast<int>(std::count_if(runs.begin(), runs.end(), is_phrase));
  EXPECT_EQ(phrases_heard, 1) << "the second danger, 1 s after the first, beeps only";
  ASSERT_FALSE(runs.empty());
  EXPECT_TRUE(is_phrase(runs.front())) << "the first danger is announced";
  const auto again = first_from(runs, marks[2]);
  ASSERT_NE(again, runs.end());
  EXPECT_LT(again->first - marks[2], kAtOnceFrames) << "the second danger beeps at once";
  EXPECT_FALSE(is_phrase(*again));
}

TEST_F(AlsaFile, TheImuLostIsToldWhileNoCueIsOnNeverOverADanger) {
  AudioParams params;
  CuePhrases phrases;
  phrases.imu_lost = tone_phrase(300.0, 0.5);            // stands in for "motion sensor lost"
  std::size_t lost_at = 0, danger_at = 0, clear_at = 0;  // frames of the stream at each
  std::uint64_t told = 0;
  bool first_told = false;
  {
    AlsaPlayback playback("stepguard_test", kRate, params.period_ms);
    MarkedOutput output(playback);
    AudioCuePlayer player(params, output, phrases, [](std::string_view, bool) {});
    player.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    lost_at = output.mark([&] {
      player.on_notice(Notice::kImuLost, monotonic_ns());    // nothing ahead: told at once
      player.on_notice(Notice::kAudioLost, monotonic_ns());  // for the motors: not heard
    });
    // The danger comes once the first notice was told whole, however slowly.
    first_told = eventually([&] { return player.notices_told() >= 1; });
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    danger_at = output.mark([&] { player.on_cue(cue(Cue::kDanger, 0.8), monotonic_ns()); });
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    player.on_notice(Notice::kImuLost, monotonic_ns());  // waits for the danger's end
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
    clear_at = output.mark([&] { player.on_cue(cue(Cue::kNone), monotonic_ns()); });
    eventually([&] { return player.notices_told() >= 2; });
    player.stop();
    told = player.notices_told();
  }
  ASSERT_TRUE(first_told);
  const std::vector<std::int16_t> samples = played();
  const auto at_s = [&](std::size_t frame) { return static_cast<double>(frame) / kRate; };
  // A notice: rising 440 then 880 Hz (the fault's two-tone falls), then its phrase. It is
  // looked for inside each run of sound, not only at its start: a player woken late loses
  // that time from the file (the null PCM under it never blocks), so on a loaded machine
  // the silence between the danger's last beep and the notice can shrink into one run.
  std::vector<std::size_t> notice_starts;
  const std::size_t tone = static_cast<std::size_t>(0.15 * kRate);
  const std::size_t notice = 2 * tone + static_cast<std::size_t>(0.4 * kRate);
  for (const auto& [start, to] : sounds(samples)) {
    for (std::size_t from = start; to - from >= notice; from += 20) {
      if (std::abs(frequency_hz(samples, from + 300, from + tone - 300, 0) - 440.0) < 20.0 &&
          std::abs(frequency_hz(samples, from + tone + 300, from + 2 * tone - 300, 0) - 880.0) <
              20.0) {
        EXPECT_NEAR(frequency_hz(samples, from + 2 * tone + 500, to - 500, 0), 300.0, 10.0);
        EXPECT_NEAR(at_s(to - from), 0.8, 0.03) << "two tones and the whole phrase";
        notice_starts.push_back(from);
        break;
      }
    }
  }
  ASSERT_EQ(notice_starts.size(), 2u);
  // A start found inside a run is within the search's first window (300 frames) of the
  // tone's onset.
  const std::size_t found_within = 400;
  EXPECT_GE(notice_starts[0] + found_within, lost_at);
  EXPECT_LT(notice_starts[0] - std::min(notice_starts[0], lost_at), kAtOnceFrames) << "at once";
  EXPECT_GE(notice_starts[1] + found_within, clear_at) << "not over the danger";
  EXPECT_LT(notice_starts[1] - std::min(notice_starts[1], clear_at), kAtOnceFrames)
      << "as soon as it is over";
  // The danger's beeps, and nothing else, between (a beep the notice ran into ends where the
  // notice starts).
  for (const auto& [from, to] : sounds(samples)) {
    if (from >= danger_at + kPeriodFrames && from < clear_at) {
      const std::size_t end =
          from < notice_starts[1] && notice_starts[1] < to ? notice_starts[1] : to;
      EXPECT_LT(at_s(end - from), 0.12) << "a beep at " << at_s(from) << " s";
    }
  }
  EXPECT_EQ(told, 2u);
}

TEST_F(AlsaFile, AnObstacleCutsTheImuNoticeOffAndItIsToldAgainInFullOnceClear) {
  AudioParams params;
  CuePhrases phrases;
  phrases.imu_lost = tone_phrase(300.0, 0.5);
  std::size_t lost_at = 0, obstacle_at = 0, clear_at = 0;  // frames of the stream at each
  std::uint64_t told = 0;
  {
    AlsaPlayback playback("stepguard_test", kRate, params.period_ms);
    MarkedOutput output(playback);
    AudioCuePlayer player(params, output, phrases, [](std::string_view, bool) {});
    player.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    lost_at = output.mark([&] { player.on_notice(Notice::kImuLost, monotonic_ns()); });
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    // Mid-phrase (checked below against the stream).
    obstacle_at = output.mark([&] { player.on_cue(cue(Cue::kObstacle, 1.0), monotonic_ns()); });
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    CueEvent clear = cue(Cue::kNone);
    clear.previous = Cue::kObstacle;
    clear_at = output.mark([&] { player.on_cue(clear, monotonic_ns()); });
    eventually([&] { return player.notices_told() >= 1; });
    player.stop();
    told = player.notices_told();
  }
  const std::vector<std::int16_t> samples = played();
  const auto runs = sounds(samples);
  ASSERT_GE(runs.size(), 2u);
  const auto at_s = [](std::size_t frame) { return static_cast<double>(frame) / kRate; };
  // Cut: the first sound (the notice) ends, running into the obstacle's beep, well before
  // its 0.8 s.
  const std::size_t from = runs[0].first;
  EXPECT_NEAR(frequency_hz(samples, from + 300, from + 3000, 0), 440.0, 20.0);
  EXPECT_LT(from - lost_at, kAtOnceFrames);
  ASSERT_LT(obstacle_at, from + static_cast<std::size_t>(0.8 * kRate) - kPeriodFrames)
      << "the obstacle did not come while the notice played";
  const double pitch = beep_pitch_hz(params, 1.0);
  bool beep_heard = false;
  for (std::size_t at = obstacle_at; at < obstacle_at + kAtOnceFrames; at += 100) {
    beep_heard =
        beep_heard ||
        std::abs(frequency_hz(samples, at, at + static_cast<std::size_t>(0.02 * kRate), 0) -
                 pitch) < 0.1 * pitch;
  }
  EXPECT_TRUE(beep_heard) << "the obstacle's beep at once";
  // Told again, whole, once clear.
  int whole = 0;
  for (const auto& [start, end] : runs) {
    if (start >= clear_at && std::abs(at_s(end - start) - 0.8) < 0.03 &&
        std::abs(frequency_hz(samples, start + 300, start + 3000, 0) - 440.0) < 20.0) {
      ++whole;
      EXPECT_LT(start - clear_at, kAtOnceFrames);
    }
  }
  EXPECT_EQ(whole, 1);
  EXPECT_EQ(told, 1u);
}

TEST(Speech, EspeakSpeaksAPhraseAheadOfTime) {
  const auto phrase = synthesise_phrase("step down ahead", "en", kRate);
  const double seconds = static_cast<double>(phrase.size()) / kRate;
  EXPECT_GT(seconds, 0.5);
  EXPECT_LT(seconds, 2.5);
  int peak = 0;
  for (const std::int16_t s : phrase) {
    peak = std::max(peak, std::abs(static_cast<int>(s)));
  }
  EXPECT_GT(peak, 3000) << "not silent";
  // Leading silence is trimmed: the phrase starts with sound.
  int early = 0;
  for (std::size_t i = 0; i < 200; ++i) {
    early = std::max(early, std::abs(static_cast<int>(phrase[i])));
  }
  EXPECT_GT(early, peak / 50);
  const auto resampled = synthesise_phrase("step down ahead", "en", 2 * kRate);
  EXPECT_NEAR(static_cast<double>(resampled.size()), 2.0 * static_cast<double>(phrase.size()),
              0.01 * static_cast<double>(phrase.size()));
  EXPECT_THROW(synthesise_phrase("step", "xx-nonexistent", kRate), AudioError);
  EXPECT_TRUE(synthesise_phrase("", "en", kRate).empty());
}

// The boundary no real ALSA device reaches here: a device that fails mid-stream and comes
// back. The player must report it, keep going, and play again once it returns.
class FailingOutput : public PcmOutput {
 public:
  void write(std::span<const std::int16_t> stereo) override {
    if (gone) {
      throw AudioError("audio device test: playback failed: No such device");
    }
    for (const std::int16_t s : stereo) {
      loud_samples += std::abs(static_cast<int>(s)) > 200;
    }
  }
  void discard() override {}
  std::int64_t queued_frames() override { return 0; }
  void reopen() override {
    ++reopens;
    if (gone) {
      throw AudioError("audio device test: cannot open: No such device");
    }
  }
  std::atomic<bool> gone{false};
  std::atomic<int> reopens{0};
  std::atomic<long> loud_samples{0};
};

TEST(AudioCuePlayer, AFailedDeviceIsReportedAndPlaysAgainWhenItReturns) {
  AudioParams params;
  params.speak = false;
  FailingOutput output;
  std::mutex m;
  std::vector<std::pair<std::string, bool>> reports;
  AudioCuePlayer player(params, output, {}, [&](std::string_view message, bool working) {
    std::lock_guard lock(m);
    reports.emplace_back(message, working);
  });
  const auto reported = [&](bool working) {
    std::lock_guard lock(m);
    return !reports.empty() && reports.back().second == working;
  };
  player.start();
  player.on_cue(cue(Cue::kWarning, 1.2), monotonic_ns());
  // Each step waits for what the last one should bring, however long a loaded machine
  // takes: the warning heard, the failure reported, the device back and heard again.
  EXPECT_TRUE(eventually([&] { return output.loud_samples.load() > 0; })) << "no warning";
  output.gone = true;
  EXPECT_TRUE(eventually([&] { return reported(false); })) << "the failure was not reported";
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // reopening fails meanwhile
  const long before_return = output.loud_samples;
  output.gone = false;
  EXPECT_TRUE(eventually([&] { return reported(true) && output.loud_samples > before_return; }));
  player.stop();
  std::lock_guard lock(m);
  ASSERT_GE(reports.size(), 2u);
  EXPECT_FALSE(reports[0].second);
  EXPECT_NE(reports[0].first.find("playback failed"), std::string::npos);
  EXPECT_TRUE(reports.back().second);
  EXPECT_GE(output.reopens.load(), 2);
  EXPECT_GT(output.loud_samples.load(), before_return) << "the warning beeps again";
}

}  // namespace
}  // namespace stepguard::audio_test
