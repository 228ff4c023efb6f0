#include "daemon/labelled_replay.h"

#include <cstdio>
#include <filesystem>
#include <map>

#include "daemon/service.h"
#include "drivers/labels_csv.h"
#include "drivers/replay_source.h"

namespace stepguard {

std::string replay_labelled(const Config& config, const std::string& dir,
                            const std::function<void(const LabelledFrame&)>& on_frame) {
  namespace fs = std::filesystem;
  std::string name = fs::path(dir).filename().string();
  if (name.empty()) {
    name = fs::path(dir).parent_path().filename().string();
  }
  std::map<std::int64_t, DropOffState> labels;
  for (const FrameLabel& l : read_labels_csv(dir + "/labels.csv")) {
    labels[l.t_ns] = l.state;
  }
  SourceParams source = config.source;
  source.path = dir;
  const StereoCalibration calibration = calibration_for(source);
  ReplaySource replay(dir, config.recording, ReplayOptions{false, false, 0});
  StereoStages stages(calibration, config.rectifier, config.matcher, config.mount, config.dropoff);
  StereoFrame frame;
  DisparityFrame disparity;
  HazardReport report;
  std::uint64_t unlabelled = 0;
  while (replay.read(frame)) {
    stages.match(frame, disparity);
    stages.perceive(disparity, report);
    const auto label = labels.find(frame.t_ns);
    const bool labelled = label != labels.end();
    unlabelled += labelled ? 0 : 1;
    on_frame({frame, disparity, report, stages, labelled,
              labelled ? label->second : DropOffState::kUnknown});
  }
  if (unlabelled > 0) {
    std::fprintf(stderr, "stepguard: %s: %llu frames have no label and are not scored\n",
                 dir.c_str(), static_cast<unsigned long long>(unlabelled));
  }
  return name;
}

}  // namespace stepguard
