// Replays generated walks through the whole pipeline and scores the warnings against the
// walks' labels (descending-stairs-low-power-stereo.txt, section 5.1 measures).

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include <thread>

#include "alerts/arbiter.h"
#include "daemon/alert_stage.h"
#include "daemon/service.h"
#include "drivers/replay_source.h"
#include "pipeline/runtime/clock.h"
#include "pipeline/runtime/stereo_pipeline.h"
#include "walk_fixture.h"

namespace stepguard::testing {
namespace {

struct Score {
  int danger = 0, danger_hit = 0;  // danger-labelled frames, and those predicted danger
  int safe = 0, safe_false_danger = 0, safe_unknown = 0;
  int warning = 0, warning_hit = 0;
  int frames = 0, correct = 0;

  void add(DropOffState label, DropOffState predicted) {
    ++frames;
    correct += label == predicted;
    if (label == DropOffState::kDanger) {
      ++danger;
      danger_hit += predicted == DropOffState::kDanger;
    } else if (label == DropOffState::kSafe) {
      ++safe;
      safe_false_danger += predicted == DropOffState::kDanger;
      safe_unknown += predicted == DropOffState::kUnknown;
    } else {
      ++warning;
      warning_hit += predicted == DropOffState::kWarning;
    }
  }
  void add(const Score& o) {
    danger += o.danger, danger_hit += o.danger_hit, safe += o.safe;
    safe_false_danger += o.safe_false_danger, safe_unknown += o.safe_unknown;
    warning += o.warning, warning_hit += o.warning_hit, frames += o.frames, correct += o.correct;
  }
  static double share(int a, int b) { return b ? static_cast<double>(a) / b : 0.0; }
  double danger_recall() const { return share(danger_hit, danger); }
  double safe_false_danger_rate() const { return share(safe_false_danger, safe); }
};

void print(const char* name, const Score& s) {
  std::printf("%-22s %6d %7d/%-5d %7.3f %8d/%-5d %7.3f %7d/%-5d %7.3f %7.3f\n", name, s.frames,
              s.danger_hit, s.danger, s.danger_recall(), s.safe_false_danger, s.safe,
              s.safe_false_danger_rate(), s.warning_hit, s.warning,
              Score::share(s.warning_hit, s.warning), Score::share(s.correct, s.frames));
}

Score score_walk(const std::string& preset, int width, int height, const Config& config,
                 bool depth_camera = false) {
  const auto walk = generated_walk(preset, 640, 480);
  std::map<std::int64_t, DropOffState> labels;
  for (const Label& l : read_labels(walk)) {
    labels[l.t_ns] = l.state;
  }
  Config c = config;
  c.rectifier.width_px = width;
  c.rectifier.height_px = height;
  Score score;
  for (const HazardReport& r :
       depth_camera ? replay_depth_walk(walk, preset, c) : replay_walk(walk, c)) {
    const auto it = labels.find(r.t_ns);
    EXPECT_NE(it, labels.end()) << "frame " << r.frame_index << " has no label";
    if (it != labels.end()) {
      score.add(it->second, r.dropoff.state);
    }
  }
  return score;
}

const std::vector<std::string>& scored_presets() {
  static const std::vector<std::string> presets{
      "flat-floor",  "curb-4cm",          "curb-12cm",          "curb-18cm",
      "stairs-down", "angled-curb-30deg", "low-texture-stairs", "noisy-stairs"};
  return presets;
}

// Every scored walk at 320x240, printed as a table, held to the paper's bounds: at least
// 95 % of danger frames called danger, at most 2 % of safe frames.
void expect_scored_walks_within_bounds(const char* title, bool depth_camera) {
  std::printf("%-22s %6s %13s %7s %14s %7s %13s %7s %7s\n", title, "frames", "danger hit", "recall",
              "safe->danger", "rate", "warning hit", "share", "acc");
  Score total;
  for (const std::string& preset : scored_presets()) {
    const Score s = score_walk(preset, 320, 240, Config{}, depth_camera);
    print(preset.c_str(), s);
    total.add(s);
  }
  print("all", total);
  EXPECT_GE(total.danger_recall(), 0.95);
  EXPECT_LE(total.safe_false_danger_rate(), 0.02);
  EXPECT_GT(total.danger, 100);
  EXPECT_GT(total.safe, 100);
}

TEST(Walks, DangerRecallAndFalseDangerAt320x240) {
  expect_scored_walks_within_bounds("walk (320x240)", false);
}

// The walks as a depth camera saw them (the scene generator's Kinect model, TUM RGB-D
// layout): every stage after matching is the stereo path's, so the same bounds hold.
TEST(Walks, DepthCameraDangerRecallAndFalseDangerAt320x240) {
  expect_scored_walks_within_bounds("depth walk (320x240)", true);
}

Cue cue_for(DropOffState state) {
  switch (state) {
    case DropOffState::kDanger:
      return Cue::kDanger;
    case DropOffState::kWarning:
      return Cue::kWarning;
    default:
      return Cue::kNone;
  }
}

TEST(Walks, DemoWalkCuesFollowEveryLabelledChangeWithinASecond) {
  const auto walk = generated_walk("demo-walk", 640, 480);
  const std::vector<Label> labels = read_labels(walk);
  const std::vector<HazardReport> reports = replay_walk(walk, Config{});
  ASSERT_EQ(reports.size(), labels.size());
  Arbiter arbiter(Config{}.arbiter);
  std::vector<std::pair<std::int64_t, Cue>> changes;
  for (const HazardReport& r : reports) {
    if (const auto event = arbiter.update(r, r.t_mono_ns)) {
      changes.emplace_back(event->t_ns, event->cue);
      std::printf("cue %-8s at %6.2f s (frame %llu)\n", std::string(to_string(event->cue)).c_str(),
                  static_cast<double>(event->t_ns - labels.front().t_ns) / 1e9,
                  static_cast<unsigned long long>(event->frame_index));
    }
  }
  int labelled_changes = 0;
  for (std::size_t i = 1; i < labels.size(); ++i) {
    if (labels[i].state == labels[i - 1].state) {
      continue;
    }
    ++labelled_changes;
    const Cue wanted = cue_for(labels[i].state);
    const std::int64_t t = labels[i].t_ns;
    bool found = false;
    double nearest_s = 1e9;
    for (const auto& [t_cue, cue] : changes) {
      if (cue == wanted) {
        const double dt = static_cast<double>(t_cue - t) / 1e9;
        nearest_s = std::abs(dt) < std::abs(nearest_s) ? dt : nearest_s;
        found = found || std::abs(dt) <= 1.0;
      }
    }
    std::printf("label %-8s at %6.2f s: cue %+.2f s\n",
                std::string(to_string(labels[i].state)).c_str(),
                static_cast<double>(t - labels.front().t_ns) / 1e9, nearest_s);
    EXPECT_TRUE(found) << "no '" << to_string(wanted)
                       << "' cue within 1 s of the labelled change at "
                       << static_cast<double>(t - labels.front().t_ns) / 1e9 << " s";
  }
  EXPECT_GE(labelled_changes, 5);
}

}  // namespace
}  // namespace stepguard::testing

namespace stepguard::testing {
namespace {

// Delivers a walk's first frames, then goes silent for 3 s, three times fault_after_s (a
// camera gone, a stalled stage): a margin for a slow or loaded machine, whose pipeline may
// still be busy with the last frames when the silence begins. Then it delivers frames again.
class StallingSource : public FrameSource {
 public:
  StallingSource(const std::filesystem::path& walk, int before, int after)
      : replay_(walk.string(), RecordingParams{}, ReplayOptions{false, false, 0}),
        before_(before),
        after_(after) {}

  bool read(StereoFrame& frame) override {
    if (delivered_ == before_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(3000));
    }
    if (delivered_ == before_ + after_ || !replay_.read(frame)) {
      return false;
    }
    // Paced like a camera at 20 Hz, so the arbiter's sensor clock and the wall agree.
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    frame.t_mono_ns = monotonic_ns();
    ++delivered_;
    return true;
  }
  cv::Size frame_size() const override { return replay_.frame_size(); }

 private:
  ReplaySource replay_;
  int before_, after_, delivered_ = 0;
};

TEST(Walks, APipelineThatStopsDeliveringIsAFaultAndRecovers) {
  const auto walk = generated_walk("flat-floor", 640, 480);
  Config config;
  config.source.path = walk.string();
  config.source.realtime = true;
  // Every frame is processed, late if the machine is slow: recovery needs a fresh window
  // of frames after the silence, which dropped frames could leave unfilled.
  config.source.keep_every_frame = true;
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* console = open_memstream(&text, &size);
  ASSERT_NE(console, nullptr);
  Logger logger(LogLevel::kError);
  {
    AlertStage alerts(config.arbiter, logger, console, nullptr);
    StallingSource source(walk, 20, 30);
    StereoPipeline pipeline(source, alerts,
                            pipeline_params(config, calibration_for(config.source)));
    alerts.start_clock(monotonic_ns());
    pipeline.start();
    pipeline.wait();
  }
  std::fclose(console);
  const std::string lines(text, size);
  std::free(text);
  std::printf("%s", lines.c_str());
  // The silence's fault, not one of a slow start (a first frame later than fault_after_s on
  // a loaded machine): it names a frame from the tenth on, the last before the silence.
  std::size_t fault = std::string::npos;
  for (std::size_t at = lines.find("FAULT"); at != std::string::npos && fault == std::string::npos;
       at = lines.find("FAULT", at + 1)) {
    const std::size_t line_start = lines.rfind('\n', at) + 1;  // npos + 1 == 0: the first line
    double t_s = 0.0;
    unsigned long long frame = 0;
    if (std::sscanf(lines.c_str() + line_start, "[%lf s] frame %llu", &t_s, &frame) == 2 &&
        frame >= 10) {
      fault = at;
    }
  }
  ASSERT_NE(fault, std::string::npos) << "a silent pipeline was not told to the user";
  EXPECT_NE(lines.find("clear", fault), std::string::npos) << "no recovery after the stall";
}

// A sink that blocks for 3 s on the first report of a frame from `block_from` on, as an
// alert stage stuck in a device call. By frame, not by report count: a loaded machine (a
// sanitizer build beside other tests) drops frames the runtime cannot keep up with, and
// then a 20th report may never come.
class BlockingSink : public ReportSink {
 public:
  static constexpr double kBlockS = 3.0;

  explicit BlockingSink(std::uint64_t block_from) : block_from_(block_from) {}
  void on_report(const HazardReport& report) override {
    if (!blocked_ && report.frame_index >= block_from_) {
      blocked_ = true;
      std::this_thread::sleep_for(std::chrono::duration<double>(kBlockS));
    }
  }

 private:
  std::uint64_t block_from_;
  bool blocked_ = false;
};

TEST(Walks, AStageStuckOnOneFrameIsNamedButWaitingForFramesIsNot) {
  // The source goes silent for 3 s after 10 frames (waiting for a camera: alive), and the
  // sink blocks for 3 s on the first report from frame 19 on (stuck: the watchdog must
  // stop).
  const auto walk = generated_walk("flat-floor", 640, 480);
  Config config;
  config.source.path = walk.string();
  BlockingSink sink(19);
  StallingSource source(walk, 10, 20);
  StereoPipeline pipeline(source, sink, pipeline_params(config, calibration_for(config.source)));
  pipeline.start();
  // Half the block: no other stage works 1.5 s on one frame, even under a sanitizer on a
  // loaded machine; the silence of the source is twice as long.
  constexpr std::int64_t kLimitNs = 1'500'000'000;
  std::map<PipelineStage, double> longest;
  while (!pipeline.finished()) {
    if (const std::optional<StageStall> stall = pipeline.stalled(monotonic_ns(), kLimitNs)) {
      longest[stall->stage] = std::max(longest[stall->stage], stall->busy_s);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  pipeline.wait();
  for (const auto& [stage, busy_s] : longest) {
    std::printf("stalled: %s, busy %.2f s\n", std::string(to_string(stage)).c_str(), busy_s);
  }
  EXPECT_EQ(longest.count(PipelineStage::kCapture), 0U) << "waiting for frames is no stall";
  ASSERT_EQ(longest.count(PipelineStage::kAlert), 1U) << "the stuck stage was not named";
  EXPECT_EQ(longest.size(), 1U) << "only the stuck stage may be called stalled";
  // Seen busy for most of its block (polled every 20 ms, late on a loaded machine) and
  // not counted from before it: a generous upper bound, the block and as much again.
  EXPECT_GT(longest[PipelineStage::kAlert], BlockingSink::kBlockS - 1.0);
  EXPECT_LT(longest[PipelineStage::kAlert], 2.0 * BlockingSink::kBlockS);
}

}  // namespace
}  // namespace stepguard::testing
