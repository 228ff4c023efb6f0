#pragma once

#include <cstdio>
#include <ctime>
#include <functional>
#include <string>

#include "config/config.h"
#include "daemon/logger.h"
#include "pipeline/runtime/stereo_pipeline.h"

namespace stepguard {

// Where the output of a pipeline run goes.
struct RunOutputs {
  std::FILE* console = nullptr;  // cue changes as lines a person reads
  std::FILE* json = nullptr;     // one JSON line per frame
  bool audio = false;            // play cues through audio.device (when audio.enabled)
  bool haptics = false;          // drive the motors on haptics.chip (when haptics.enabled)
};

// Loads the configuration again for a reload (SIGHUP); throws ConfigError naming the file,
// line, column and key of what is wrong.
using ConfigReload = std::function<Config()>;

// Builds the source, the stages and the alert sink from config, runs until the source ends
// or SIGINT/SIGTERM arrives, and joins every thread. Returns the last run's figures. Errors
// of the recording or the configuration come out as exceptions naming what failed.
// Under systemd (ServiceNotifier) it says READY=1 once the first frame pair is through,
// keeps STATUS= current, and feeds the watchdog while no stage is stalled
// (runtime.stall_s). SIGHUP reloads: a config that loads replaces the running one (the
// stages, the source and the outputs are built again from it); one that does not is
// logged and refused, and the old one keeps running.
// The caller must have blocked SIGINT, SIGTERM and SIGHUP (block_stop_signals) before any
// thread exists, so they are taken here and never interrupt a stage.
PipelineStats run_service(const Config& config, const RunOutputs& outputs, Logger& logger,
                          const ConfigReload& reload = {});

// Process-wide settings a config makes (OpenCV's thread count).
void apply_process_settings(const Config& config);

// Blocks SIGINT, SIGTERM and SIGHUP in the calling thread and those it creates. main()
// calls it first, before any thread and any slow initialisation, so that a stop or a
// reload at any moment of startup waits, pending, for the service to take it. A thread
// that existed before (a runtime's) takes them through a handler that keeps them for
// wait_stop_signal, instead of their default action.
void block_stop_signals();

// Waits up to `timeout` for SIGINT, SIGTERM or SIGHUP; returns it, or 0 or -1 for none.
int wait_stop_signal(const timespec& timeout);

// Undoes block_stop_signals, for the verbs that take no signals of their own (a pending
// one then acts as it would have: Ctrl-C ends an evaluation).
void unblock_stop_signals();

// Takes a pending SIGTERM or SIGINT, if one is pending, and returns it (0 when none): a
// stop that came during a slow start ends the start there, cleanly.
int take_pending_stop_signal();

// The calibration a config names: its calibration file, else the recording's sensor.yaml.
StereoCalibration calibration_for(const SourceParams& source);

// The pipeline parameters a config gives for a calibration.
PipelineParams pipeline_params(const Config& config, const StereoCalibration& calibration);

}  // namespace stepguard
