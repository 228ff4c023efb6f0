#include "daemon/tools/labelled_replay.h"

#include <cstdio>
#include <filesystem>
#include <map>

#include <unistd.h>

#include "daemon/service.h"
#include "drivers/labels_csv.h"
#include "drivers/recording_error.h"
#include "drivers/replay_source.h"
#include "pipeline/runtime/clock.h"

namespace stepguard {

namespace {

// Progress of a long run on stderr: a line rewritten in place on a terminal, plain lines
// every quarter of the way (and at the end) otherwise, so a log stays readable.
class Progress {
 public:
  Progress(std::string name, std::uint64_t total)
      : name_(std::move(name)),
        total_(total),
        terminal_(isatty(STDERR_FILENO) == 1),
        start_ns_(monotonic_ns()) {}

  void frame_done() {
    ++done_;
    if (terminal_ ? (done_ % 10 == 0) : (total_ >= 4 && done_ % (total_ / 4) == 0)) {
      print(terminal_ ? "\r" : "");
    }
  }

  void finish() {
    if (printed_ != done_) {
      print(terminal_ ? "\r" : "");
    }
  }

 private:
  void print(const char* start) {
    printed_ = done_;
    const double elapsed_s = static_cast<double>(monotonic_ns() - start_ns_) / 1e9;
    const double fps = elapsed_s > 0.0 ? static_cast<double>(done_) / elapsed_s : 0.0;
    const double left_s =
        fps > 0.0 ? static_cast<double>(total_ - std::min(done_, total_)) / fps : 0.0;
    std::fprintf(stderr, "%s%s: %llu/%llu frames, %.0f frames/s, %.0f s left%s", start,
                 name_.c_str(), static_cast<unsigned long long>(done_),
                 static_cast<unsigned long long>(total_), fps, left_s,
                 terminal_ && done_ < total_ ? "   " : "\n");
  }

  std::string name_;
  std::uint64_t total_;
  std::uint64_t done_ = 0;
  std::uint64_t printed_ = 0;
  bool terminal_;
  std::int64_t start_ns_;
};

}  // namespace

std::string scene_name(const std::string& dir) {
  namespace fs = std::filesystem;
  std::string name = fs::path(dir).filename().string();
  return name.empty() ? fs::path(dir).parent_path().filename().string() : name;
}

std::string replay_labelled(const Config& config, const std::string& dir,
                            const std::function<void(const LabelledFrame&)>& on_frame,
                            const StereoCalibration* given) {
  const std::string name = scene_name(dir);
  std::map<std::int64_t, DropOffState> labels;
  for (const FrameLabel& l : read_labels_csv(dir + "/labels.csv")) {
    labels[l.t_ns] = l.state;
  }
  SourceParams source = config.source;
  source.path = dir;
  const StereoCalibration calibration = given != nullptr ? *given : calibration_for(source);
  ReplaySource replay(dir, config.recording, ReplayOptions{false, false, 0});
  StereoStages stages(pipeline_params(config, calibration));
  stages.keep_height_histograms(true);  // training and evaluation read them
  StereoFrame frame;
  DisparityFrame disparity;
  HazardReport report;
  std::uint64_t unlabelled = 0;
  Progress progress(name, replay.stats().pairs);
  while (replay.read(frame)) {
    progress.frame_done();
    stages.match(frame, disparity);
    stages.perceive(disparity, report);
    const auto label = labels.find(frame.t_ns);
    const bool labelled = label != labels.end();
    unlabelled += labelled ? 0 : 1;
    on_frame({frame, disparity, report, stages, labelled,
              labelled ? label->second : DropOffState::kUnknown});
  }
  progress.finish();
  // Scores of no frame are NaN, which must never be printed as a result.
  if (unlabelled == replay.stats().delivered) {
    throw RecordingError(dir + "/labels.csv: labels none of the recording's " +
                         std::to_string(unlabelled) + " frames; nothing to score");
  }
  if (unlabelled > 0) {
    std::fprintf(stderr, "stepguard: %s: %llu frames have no label and are not scored\n",
                 dir.c_str(), static_cast<unsigned long long>(unlabelled));
  }
  return name;
}

}  // namespace stepguard
