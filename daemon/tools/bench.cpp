#include "daemon/tools/bench.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <exception>

#include "daemon/alert_stage.h"
#include "daemon/logger.h"
#include "daemon/service.h"
#include "daemon/tools/output_bench.h"
#include "drivers/replay_source.h"

namespace stepguard {

namespace {

struct PassResult {
  PipelineStats stats;
  std::uint64_t frames = 0;
};

PassResult run_pass(const Config& config, const StereoCalibration& calibration, bool paced,
                    std::uint64_t frames, Logger& logger) {
  Config pass = config;
  pass.source.realtime = paced;
  ReplaySource source(pass.source.path, pass.recording, ReplayOptions{paced, false, frames});
  AlertStage alerts(pass.arbiter, logger, nullptr, nullptr);
  StereoPipeline pipeline(source, alerts, pipeline_params(pass, calibration));
  pipeline.start();
  pipeline.wait();
  return {pipeline.stats(), source.stats().delivered};
}

int bench_one(const Config& config, const BenchRequest& request, int width, int height) {
  Config c = config;
  c.rectifier.width_px = width;
  c.rectifier.height_px = height;
  Logger logger(LogLevel::kError);
  apply_process_settings(c);
  const StereoCalibration calibration = calibration_for(c.source);
  const PassResult fast = run_pass(c, calibration, false, request.fast_frames, logger);
  PassResult paced;
  if (request.paced_frames > 0) {
    paced = run_pass(c, calibration, true, request.paced_frames, logger);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const PipelineStats& f = fast.stats;
  const PipelineStats& p = paced.stats;
  const std::uint64_t dropped =
      p.dropped_before_match + p.dropped_before_perceive + p.dropped_before_alert;
  std::printf("%4dx%-4d %7.1f %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %6" PRIu64 "/%-6" PRIu64
              " %8.1f\n",
              width, height, static_cast<double>(f.frames_reported) / f.wall_s, f.capture.median_ms,
              f.match.median_ms, f.match.p99_ms, f.perceive.median_ms, f.perceive.p99_ms,
              p.end_to_end.median_ms, p.end_to_end.p99_ms, dropped, paced.frames,
              static_cast<double>(usage.ru_maxrss) / 1024.0);
  std::fflush(stdout);
  return 0;
}

}  // namespace

int run_bench(const Config& config, const BenchRequest& request) {
  std::printf("recording: %s\n", config.source.path.c_str());
  std::printf(
      "fast pass: as fast as possible, lossless (fps, stage times); paced pass: at the recorded "
      "rate, newest frame wins (capture-to-cue latency, drops)\n"
      "decode = reading the recording's two PNGs (a camera source has no such step)\n");
  std::printf("%-9s %7s %8s %8s %8s %8s %8s %8s %8s %13s %8s\n", "size", "fps", "decode50",
              "match50", "match99", "perc50", "perc99", "e2e50", "e2e99", "dropped/paced",
              "peakMiB");
  std::printf("%-9s %7s %8s %8s %8s %8s %8s %8s %8s %13s %8s\n", "", "(fast)", "ms", "ms", "ms",
              "ms", "ms", "(paced)", "(paced)", "frames", "RSS");
  std::fflush(stdout);
  int status = 0;
  for (const auto& [width, height] : request.resolutions) {
    const pid_t child = fork();
    if (child == 0) {
      int code = 1;
      try {
        code = bench_one(config, request, width, height);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "stepguard bench: %dx%d: %s\n", width, height, e.what());
      }
      std::fflush(nullptr);
      _exit(code);
    }
    int child_status = 0;
    waitpid(child, &child_status, 0);
    if (!WIFEXITED(child_status) || WEXITSTATUS(child_status) != 0) {
      status = 1;
    }
  }
  if (request.audio_cues > 0 && run_audio_bench(config, request.audio_cues) != 0) {
    status = 1;
  }
  if (request.haptic_cues > 0 && run_haptic_bench(config, request.haptic_cues) != 0) {
    status = 1;
  }
  return status;
}

}  // namespace stepguard
