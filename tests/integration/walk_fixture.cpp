#include "walk_fixture.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

#include "daemon/configured_source.h"
#include "daemon/logger.h"
#include "daemon/service.h"
#include "drivers/replay_source.h"
#include "drivers/tum_rgbd_source.h"
#include "pipeline/runtime/stereo_pipeline.h"
#include "tools/scenegen/presets.h"
#include "tools/scenegen/sequence.h"

namespace stepguard::testing {

namespace fs = std::filesystem;

fs::path generated_walk(const std::string& preset, int width, int height) {
  scenegen::Scene scene = scenegen::preset(preset);
  scenegen::set_resolution(scene, width, height);
  return generated_scene(scene,
                         preset + "-" + std::to_string(width) + "x" + std::to_string(height));
}

fs::path generated_scene(const scenegen::Scene& walk, const std::string& name) {
  const fs::path dir = fs::path(STEPGUARD_GENERATED_DIR) / name;
  scenegen::Scene scene = walk;
  // A walk of an older layout, without the depth camera's sequence, the IMU its scene now
  // has or the PGM views, is rendered again.
  const auto complete = [&] {
    if (!fs::exists(dir / "labels.csv") || !fs::exists(dir / "depth.txt") ||
        (scene.imu.rate_hz != 0.0 && !fs::exists(dir / "mav0" / "imu0" / "data.csv"))) {
      return false;
    }
    std::ifstream written(dir / "scene.yaml");
    const std::string yaml{std::istreambuf_iterator<char>(written), {}};
    return yaml.find("pgm_views: true") != std::string::npos;  // not PNG views, as before
  };
  if (complete()) {
    return dir;
  }
  scene.output.tum_rgbd = true;  // the same walk as a depth camera saw it
  // Replayed hundreds of times in a run: PNG's decoding was most of each replay.
  scene.output.pgm_views = true;
  // Rendered under a name of this process's own and renamed when complete, so a killed run
  // leaves no half-written walk and two test processes never write into one folder.
  const fs::path partial = dir.string() + ".partial-" + std::to_string(::getpid());
  fs::remove_all(partial);
  scenegen::write_sequence(scene, partial.string());
  std::error_code error;
  if (fs::exists(dir) && !complete()) {
    fs::remove_all(dir, error);  // what an interrupted run of an older layout left
  }
  fs::rename(partial, dir, error);
  if (error) {
    fs::remove_all(partial);
    if (!fs::exists(dir / "labels.csv")) {
      throw std::runtime_error(dir.string() +
                               ": cannot store the rendered walk: " + error.message());
    }
  }
  return dir;
}

std::vector<Label> read_labels(const fs::path& walk) {
  return read_labels_csv((walk / "labels.csv").string());
}

std::vector<HazardReport> replay_walk(const fs::path& walk, const Config& config) {
  Config c = config;
  c.source.path = walk.string();
  c.source.realtime = false;
  ReplaySource source(c.source.path, c.recording, ReplayOptions{false, false, 0});
  CollectingSink sink;
  StereoPipeline pipeline(source, sink, pipeline_params(c, calibration_for(c.source)));
  pipeline.start();
  pipeline.wait();
  return sink.reports;
}

std::vector<HazardReport> replay_depth_walk(const fs::path& walk, const std::string& preset,
                                            const Config& config) {
  Config c = config;
  c.source.type = SourceType::kTumRgbd;
  c.source.path = walk.string();
  c.source.realtime = false;
  // The rendered rig's left camera is the depth camera, at the walk's size.
  const cv::Size size =
      TumRgbdSource(c.source.path, c.depth, c.recording, ReplayOptions{false, false, 0})
          .frame_size();
  scenegen::Scene scene = scenegen::preset(preset);
  scenegen::set_resolution(scene, size.width, size.height);
  c.depth.width_px = size.width;
  c.depth.height_px = size.height;
  c.depth.focal_px = scene.rig.focal_px;
  c.depth.cx_px = scene.rig.cx();
  c.depth.cy_px = scene.rig.cy();
  TumRgbdSource source(c.source.path, c.depth, c.recording, ReplayOptions{false, false, 0});
  CollectingSink sink;
  StereoPipeline pipeline(source, sink, pipeline_params(c, configured_calibration(c)));
  pipeline.start();
  pipeline.wait();
  return sink.reports;
}

AlsaFileCapture::AlsaFileCapture(const std::string& name, const std::string& pcm)
    : dir_(fs::path(::testing::TempDir()) / name), raw_(dir_ / "played.raw") {
  fs::remove_all(dir_);
  fs::create_directories(dir_);
  std::ofstream conf(dir_ / "asound.conf");
  conf << "pcm." << pcm << " {\n  type file\n  slave.pcm { type null }\n  file \"" << raw_.string()
       << "\"\n  format \"raw\"\n}\n";
  conf.close();
  setenv("ALSA_CONFIG_PATH", (dir_ / "asound.conf").c_str(), 1);
}

AlsaFileCapture::~AlsaFileCapture() {
  unsetenv("ALSA_CONFIG_PATH");
}

std::vector<std::int16_t> AlsaFileCapture::played() const {
  std::ifstream in(raw_, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::int16_t> samples(bytes.size() / 2);
  std::memcpy(samples.data(), bytes.data(), samples.size() * 2);
  return samples;
}

ServicePlay played_by_service(Config config, const std::string& name) {
  AlsaFileCapture capture(name, "walk_capture");
  config.source.realtime = true;
  config.source.keep_every_frame = true;
  config.arbiter.fault_after_s = 30.0;
  config.audio.device = "walk_capture";
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> json(std::tmpfile(), &std::fclose);
  if (!json) {
    throw std::runtime_error("played_by_service: no temporary file for the JSON lines");
  }
  RunOutputs outputs;
  outputs.audio = true;
  outputs.json = json.get();
  Logger logger(LogLevel::kWarning);
  block_stop_signals();
  run_service(config, outputs, logger);

  ServicePlay play;
  play.stereo = capture.played();
  std::rewind(json.get());
  char line[4096];
  long long first_t_ns = -1;
  while (std::fgets(line, sizeof line, json.get()) != nullptr) {
    long long t_ns = 0;
    const char* cue = std::strstr(line, "\"cue\":\"");
    if (std::sscanf(line, "{\"t_ns\":%lld", &t_ns) != 1 || cue == nullptr) {
      continue;
    }
    cue += 7;
    const std::string value(cue, std::strcspn(cue, "\""));
    if (first_t_ns < 0) {
      first_t_ns = t_ns;
    }
    if (play.cues.empty() ? value != "none" : value != play.cues.back().cue) {
      play.cues.push_back({static_cast<double>(t_ns - first_t_ns) / 1e9, value});
    }
  }
  return play;
}

}  // namespace stepguard::testing
