// A walk replayed paced through the service with audio on, played through real ALSA into
// a file PCM: the cues must follow the labels (nothing on the safe floor, the warning within
// a second of its label, the danger within a second of its, none once the floor is safe
// again: on the frames' timestamps, the same at any machine speed), and the sounds must
// tell them in order (a warning beep first, the spoken danger, then beeps higher than the
// warning's). Where a sound falls in the stream moves with the machine's load (the file
// PCM's null device never blocks, and a player woken late loses that time), so positions
// in the stream are printed, not asserted; cue-to-sound latency is measured on a real card
// in the device VM.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "alerts/tone.h"
#include "daemon/logger.h"
#include "daemon/service.h"
#include "walk_fixture.h"

namespace stepguard::testing {
namespace {

namespace fs = std::filesystem;

struct SoundRun {
  std::size_t first = 0, end = 0;  // frames
};

std::vector<SoundRun> sound_runs(const std::vector<std::int16_t>& stereo, int rate) {
  std::vector<SoundRun> runs;
  // Gaps inside a phrase are shorter than the 0.22 s between danger beeps.
  const auto gap = static_cast<std::size_t>(0.12 * rate);
  for (std::size_t i = 0; i < stereo.size() / 2; ++i) {
    if (std::abs(stereo[2 * i]) > 200 || std::abs(stereo[2 * i + 1]) > 200) {
      if (!runs.empty() && i - runs.back().end < gap) {
        runs.back().end = i + 1;
      } else {
        runs.push_back({i, i + 1});
      }
    }
  }
  return runs;
}

double zero_crossing_hz(const std::vector<std::int16_t>& stereo, const SoundRun& r, int rate) {
  int crossings = 0;
  for (std::size_t i = r.first + 1; i < r.end; ++i) {
    crossings += (stereo[2 * (i - 1)] < 0) != (stereo[2 * i] < 0);
  }
  return crossings / 2.0 / (static_cast<double>(r.end - r.first) / rate);
}

TEST(AudioWalk, SoundsFollowTheLabelsOfACurbWalk) {
  const fs::path walk = generated_walk("curb-12cm", 640, 480);
  Config config;
  config.source.path = walk.string();
  const ServicePlay play = played_by_service(config, "stepguard-audio-walk");
  const std::vector<std::int16_t>& stereo = play.stereo;
  const int rate = config.audio.sample_rate_hz;
  const auto runs = sound_runs(stereo, rate);

  // Label changes of the walk, in seconds from its first frame.
  const std::vector<Label> labels = read_labels(walk);
  double warning_s = -1, danger_s = -1, safe_again_s = -1;
  for (const Label& l : labels) {
    const double t = static_cast<double>(l.t_ns - labels.front().t_ns) / 1e9;
    if (l.state == DropOffState::kWarning && warning_s < 0)
      warning_s = t;
    if (l.state == DropOffState::kDanger && danger_s < 0)
      danger_s = t;
    if (l.state == DropOffState::kSafe && danger_s >= 0 && safe_again_s < 0)
      safe_again_s = t;
  }
  ASSERT_GT(warning_s, 1.0);
  ASSERT_GT(danger_s, warning_s);
  ASSERT_GT(safe_again_s, danger_s);
  const auto at_s = [&](std::size_t frame) { return static_cast<double>(frame) / rate; };

  std::printf("labels: warning %.2f s, danger %.2f s, safe again %.2f s\n", warning_s, danger_s,
              safe_again_s);
  for (const CueChange& c : play.cues) {
    std::printf("cue %s at %.2f s of the walk\n", c.cue.c_str(), c.t_s);
  }
  for (const SoundRun& r : runs) {
    std::printf("sound %.2f-%.2f s of the stream, %.0f Hz\n", at_s(r.first), at_s(r.end),
                zero_crossing_hz(stereo, r, rate));
  }
  // The decisions: nothing on the safe floor before the curb, the warning within a second
  // of its label, then the danger within a second of its, and no cue once the floor has
  // been safe again for the cue's hold.
  ASSERT_GE(play.cues.size(), 3u);
  EXPECT_EQ(play.cues[0].cue, "warning");
  EXPECT_GT(play.cues[0].t_s, warning_s - 0.2) << "a cue on the safe floor";
  EXPECT_LT(play.cues[0].t_s, warning_s + 1.0);
  EXPECT_EQ(play.cues[1].cue, "danger");
  EXPECT_GT(play.cues[1].t_s, danger_s - 0.2);
  EXPECT_LT(play.cues[1].t_s, danger_s + 1.0);
  EXPECT_EQ(play.cues.back().cue, "none") << "the cue clears";
  EXPECT_LT(play.cues.back().t_s, safe_again_s + config.arbiter.hold_s + 0.5);

  // The sounds, in that order: the warning beep, at a pitch between far and near, first;
  ASSERT_GE(runs.size(), 3u);
  const double warning_hz = zero_crossing_hz(stereo, runs[0], rate);
  EXPECT_GT(warning_hz, config.audio.far_tone_hz * 0.97);
  EXPECT_LT(warning_hz, config.audio.near_tone_hz);
  // then the danger's spoken phrase (a long sound);
  const auto phrase = std::find_if(runs.begin(), runs.end(),
                                   [&](const SoundRun& r) { return at_s(r.end - r.first) > 0.4; });
  ASSERT_NE(phrase, runs.end());
  EXPECT_NE(phrase, runs.begin()) << "the warning beep comes before the phrase";
  // then beeps, higher than the warning's: the edge is nearer;
  ASSERT_NE(phrase + 1, runs.end());
  EXPECT_GT(zero_crossing_hz(stereo, *(phrase + 1), rate), warning_hz);
  // and silence once the cue has cleared: the walk runs on for seconds after it, so the
  // stream holds more than 0.3 s of silence after the last sound even when the player was
  // woken late.
  EXPECT_GT(at_s(stereo.size() / 2 - runs.back().end), 0.3) << "silence at the walk's end";
}

}  // namespace
}  // namespace stepguard::testing
