#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "config/config.h"
#include "drivers/labels_csv.h"
#include "pipeline/hazards/hazard_report.h"
#include "pipeline/runtime/report_sink.h"
#include "tools/scenegen/scene.h"

namespace stepguard::testing {

using Label = FrameLabel;

// Renders a scene generator preset into a folder under the build tree once per test run
// (and keeps it for the next run: a preset and its size name it).
std::filesystem::path generated_walk(const std::string& preset, int width, int height);

// The same for a scene of the test's own, stored under name (which must change with it).
std::filesystem::path generated_scene(const scenegen::Scene& scene, const std::string& name);

// Reads labels.csv of a generated walk.
std::vector<Label> read_labels(const std::filesystem::path& walk);

// Points ALSA at a configuration holding one "file" PCM named `pcm` (over the "null" PCM)
// that writes the raw samples it is given into a folder of the test's own, until the
// object goes; played() reads them back (interleaved S16).
class AlsaFileCapture {
 public:
  AlsaFileCapture(const std::string& name, const std::string& pcm);
  ~AlsaFileCapture();

  AlsaFileCapture(const AlsaFileCapture&) = delete;
  AlsaFileCapture& operator=(const AlsaFileCapture&) = delete;

  std::vector<std::int16_t> played() const;

 private:
  std::filesystem::path dir_;
  std::filesystem::path raw_;
};

// A cue the service chose, at the time of the frame it chose it on (s from the first).
struct CueChange {
  double t_s = 0.0;
  std::string cue;
};

// What the service played and what it decided in one run.
struct ServicePlay {
  std::vector<std::int16_t> stereo;  // interleaved S16, as the device was given it
  std::vector<CueChange> cues;       // every change of the cue, in order
};

// Runs the service paced over config's source with audio on (and the device pointed at an
// AlsaFileCapture named `name`) until the source ends. Every frame is taken, late when the
// machine is slow or loaded (source.keep_every_frame), so the decisions are the same at any
// speed; only where the sounds fall in the stream moves with it. "Frames stopped" is not
// under test here (arbiter.fault_after_s 30 s): a slow first frame is no fault of the walk.
ServicePlay played_by_service(Config config, const std::string& name);

// Keeps every report, for scoring after the run.
class CollectingSink : public ReportSink {
 public:
  void on_report(const HazardReport& report) override { reports.push_back(report); }
  std::vector<HazardReport> reports;
};

// Runs the pipeline (lossless, as fast as possible) over a walk with a config.
std::vector<HazardReport> replay_walk(const std::filesystem::path& walk, const Config& config);

// The same over the walk's depth camera sequence (TUM RGB-D layout, source.type tum-rgbd),
// with the depth section set to the preset's rendered camera.
std::vector<HazardReport> replay_depth_walk(const std::filesystem::path& walk,
                                            const std::string& preset, const Config& config);

}  // namespace stepguard::testing
