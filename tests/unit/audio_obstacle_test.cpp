#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>

#include "alerts/audio_cue_player.h"
#include "alerts/tone.h"
#include "alsa_file_fixture.h"
#include "drivers/alsa_playback.h"
#include "pipeline/runtime/clock.h"

namespace stepguard::audio_obstacle_test {
namespace {

using testing::AlsaFile;
using testing::cue;
using testing::frequency_hz;
using testing::kRate;
using testing::rms;
using testing::sounds;

// The navigation paper's sound map (section 6): an obstacle is two short beeps whose pitch
// follows its distance, in the ear of its side, again every obstacle_repeat_s.
TEST_F(AlsaFile, AnObstacleIsADoubleBeepAtItsPitchInTheEarOfItsSide) {
  AudioParams params;
  params.obstacle_repeat_s = 0.5;
  std::int64_t t_cue_ns = 0, t_end_ns = 0;
  {
    AlsaPlayback playback("stepguard_test", kRate, params.period_ms);
    AudioCuePlayer player(params, playback, {}, [](std::string_view, bool) {});
    player.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    player.on_hazard(1.2, Side::kRight);
    t_cue_ns = monotonic_ns();
    player.on_cue(cue(Cue::kObstacle, 1.2, Side::kRight), t_cue_ns);
    // Pairs at 0, 0.5 and 1 s: the third starts 0.4 s before the end, a margin for a
    // player woken late.
    std::this_thread::sleep_for(std::chrono::milliseconds(1400));
    player.stop();
    t_end_ns = monotonic_ns();
  }
  const std::vector<std::int16_t> samples = played();
  // Beeps apart by less than the default gap of sounds() would merge: split at 20 frames.
  const auto beeps = sounds(samples, 200, 20);
  ASSERT_GE(beeps.size(), 5u) << "two double beeps, and the next one's first, in 1.4 s";
  // Repeats are spaced on the player's stream clock, which never runs ahead of the wall by
  // more than its two periods of lead: no more pairs than the time allows.
  const double played_s = static_cast<double>(t_end_ns - t_cue_ns) / 1e9;
  EXPECT_LE(static_cast<double>((beeps.size() + 1) / 2),
            1.0 + (played_s + 0.03) / params.obstacle_repeat_s)
      << "double beeps too often";
  const double short_s = params.beep_s / 2.0;
  const double period_s = params.period_ms / 1000.0;
  // Each pair followed by another is whole (stop may cut the last).
  for (std::size_t k = 0; k + 2 < beeps.size(); k += 2) {
    for (const std::size_t b : {k, k + 1}) {
      const double length_s = static_cast<double>(beeps[b].second - beeps[b].first) / kRate;
      EXPECT_NEAR(length_s, short_s, 0.006) << b;
    }
    // A pair is one sound, written without a break: its spacing holds at any load.
    const double tap_gap_s = static_cast<double>(beeps[k + 1].first - beeps[k].first) / kRate;
    EXPECT_NEAR(tap_gap_s, 2.0 * short_s, 0.006) << "the second beep one beep later";
    // Between pairs, a player woken late skips the silence it slept through: in the file
    // the spacing only comes out shorter (and up to a period longer, rounded to periods).
    const double spacing_s = static_cast<double>(beeps[k + 2].first - beeps[k].first) / kRate;
    EXPECT_LE(spacing_s, params.obstacle_repeat_s + period_s + 0.001) << k;
    EXPECT_GT(spacing_s, 3.0 * short_s) << k;
    const double pitch = beep_pitch_hz(params, 1.2);
    EXPECT_NEAR(frequency_hz(samples, beeps[k].first, beeps[k].second, 1), pitch, 0.06 * pitch);
    const PanGains g = pan_gains(side_pan(Side::kRight));
    const double right = rms(samples, beeps[k].first, beeps[k].second, 1);
    const double left = rms(samples, beeps[k].first, beeps[k].second, 0);
    EXPECT_NEAR(right / left, g.right / g.left, 0.05 * g.right / g.left);
  }
  // A nearer obstacle sounds higher (the pitch is the same map as the drop-offs').
  EXPECT_GT(beep_pitch_hz(params, 0.6), beep_pitch_hz(params, 1.2));
}

// A staircase is named ("stairs up"), then guided by the obstacle's double beeps; one that
// turns out to go down is named anew. Phrases here are tones of their own pitch, so the
// capture tells which was said.
TEST_F(AlsaFile, AStaircaseIsNamedThenBeepedAndNamedAgainWhenItsDirectionChanges) {
  AudioParams params;
  params.obstacle_repeat_s = 0.4;
  const auto tone_of = [](double hz) {
    std::vector<std::int16_t> phrase(static_cast<std::size_t>(0.3 * kRate));
    for (std::size_t i = 0; i < phrase.size(); ++i) {
      phrase[i] = static_cast<std::int16_t>(
          12000.0 * std::sin(2.0 * std::numbers::pi * hz * static_cast<double>(i) / kRate));
    }
    return phrase;
  };
  CuePhrases phrases;
  phrases.stairs_up = tone_of(300.0);
  phrases.stairs_down = tone_of(2500.0);
  {
    AlsaPlayback playback("stepguard_test", kRate, params.period_ms);
    AudioCuePlayer player(params, playback, phrases, [](std::string_view, bool) {});
    player.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    CueEvent up = cue(Cue::kStairs, 1.5, Side::kCentre);
    up.stairs = StairDirection::kUp;
    player.on_cue(up, monotonic_ns());
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    CueEvent down = up;
    down.previous = Cue::kStairs;
    down.stairs = StairDirection::kDown;
    player.on_cue(down, monotonic_ns());
    // Long enough for the new phrase and its beeps to be written whole, however late.
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    player.stop();
  }
  const std::vector<std::int16_t> samples = played();
  const auto runs = sounds(samples, 200, 20);
  ASSERT_GE(runs.size(), 4u);
  const auto length_s = [&](std::size_t k) {
    return static_cast<double>(runs[k].second - runs[k].first) / kRate;
  };
  // The phrase runs into the first beep of the pair (no gap between them).
  EXPECT_GT(length_s(0), 0.3);
  EXPECT_NEAR(frequency_hz(samples, runs[0].first, runs[0].first + kRate / 5, 0), 300.0, 15.0);
  // Then beeps only, until the staircase turns out to go down: that phrase, at its pitch.
  std::size_t named_again = 0;
  for (std::size_t k = 1; k < runs.size(); ++k) {
    if (length_s(k) > 0.3) {
      named_again = k;
      break;
    }
    EXPECT_LT(length_s(k), 0.06) << "beep " << k;
  }
  ASSERT_GT(named_again, 1u);
  EXPECT_NEAR(
      frequency_hz(samples, runs[named_again].first, runs[named_again].first + kRate / 5, 0),
      2500.0, 60.0);
}

}  // namespace
}  // namespace stepguard::audio_obstacle_test
