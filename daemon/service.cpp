#include "daemon/service.h"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "alerts/audio_cue_player.h"
#include "alerts/haptic_player.h"
#include "config/imu_axes.h"
#include "daemon/alert_stage.h"
#include "daemon/configured_source.h"
#include "daemon/row_correction_keeper.h"
#include "daemon/service_notifier.h"
#include "drivers/alsa_playback.h"
#include "drivers/calibration_io.h"
#include "drivers/gpiod_motor_lines.h"
#include "drivers/imu_frame_source.h"
#include "drivers/replay_source.h"
#include "drivers/row_correction_file.h"
#include "drivers/speech_synth.h"
#include "pipeline/runtime/clock.h"

namespace stepguard {

namespace {

// A stop signal taken by a thread that does not block it: one that a runtime or a library
// started before main (ThreadSanitizer's does), where the default action would end the
// process uncleanly. The handler keeps it for the service's loop; a stop outranks a reload.
std::atomic<int> caught_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the handler stores without a lock");

extern "C" void keep_stop_signal(int signal) {
  if (signal != SIGHUP || caught_signal.load() == 0) {
    caught_signal.store(signal);
  }
}

sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  return set;
}

}  // namespace

void block_stop_signals() {
  struct sigaction action = {};
  action.sa_handler = &keep_stop_signal;
  sigemptyset(&action.sa_mask);
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
    sigaction(signal, &action, nullptr);
  }
  const sigset_t set = stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

void unblock_stop_signals() {
  struct sigaction action = {};
  action.sa_handler = SIG_DFL;
  sigemptyset(&action.sa_mask);
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
    sigaction(signal, &action, nullptr);
  }
  const sigset_t set = stop_signals();
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
}

int wait_stop_signal(const timespec& timeout) {
  if (const int caught = caught_signal.exchange(0); caught != 0) {
    return caught;
  }
  const sigset_t set = stop_signals();
  const int signal = sigtimedwait(&set, nullptr, &timeout);
  if (signal > 0) {
    return signal;
  }
  return caught_signal.exchange(0);
}

int take_pending_stop_signal() {
  if (const int caught = caught_signal.load(); caught == SIGINT || caught == SIGTERM) {
    caught_signal.store(0);
    return caught;
  }
  sigset_t pending;
  sigemptyset(&pending);
  sigpending(&pending);
  for (const int signal : {SIGTERM, SIGINT}) {
    if (sigismember(&pending, signal) == 1) {
      sigset_t one;
      sigemptyset(&one);
      sigaddset(&one, signal);
      const timespec now{0, 0};
      return sigtimedwait(&one, nullptr, &now) == signal ? signal : 0;
    }
  }
  return 0;
}

StereoCalibration calibration_for(const SourceParams& source) {
  if (!source.calibration_file.empty()) {
    return read_calibration_file(source.calibration_file);
  }
  return read_euroc_calibration(source.path + "/mav0");
}

PipelineParams pipeline_params(const Config& config, const StereoCalibration& calibration) {
  PipelineParams params;
  params.calibration = calibration;
  params.rectifier = config.rectifier;
  params.matcher = config.matcher;
  params.mount = config.mount;
  params.dropoff = config.dropoff;
  params.ground = config.ground;
  params.ground_fit = config.ground_fit;
  params.gait = config.gait;
  params.obstacles = config.obstacles;
  params.accessible = config.accessible;
  params.staircase = config.staircase;
  params.frozen = config.frozen;
  params.calibration_check = config.calibration_check;
  params.runtime = config.runtime;
  // Paced like a camera, a slow stage drops frames; as fast as possible, every frame counts,
  // and so it does paced with source.keep_every_frame (a replay that then falls behind the
  // recording's pace, never ahead). Live cameras are always paced by the world.
  const bool recording = is_recording_source(config.source.type);
  params.drop_policy = recording && (!config.source.realtime || config.source.keep_every_frame)
                           ? DropPolicy::kLossless
                           : DropPolicy::kNewestWins;
  return params;
}

namespace {

// The audio path of the service: an ALSA device and the player on it, with its phrases
// spoken ahead of time. A phrase espeak-ng cannot speak leaves that cue to its beeps.
struct AudioPath {
  std::unique_ptr<AlsaPlayback> playback;
  std::unique_ptr<AudioCuePlayer> player;
};

// on_working(working): the device failed or came back, from the player's thread.
AudioPath make_audio(const AudioParams& params, Logger& logger,
                     std::function<void(bool working)> on_working) {
  CuePhrases phrases;
  if (params.speak) {
    for (auto [text, out] : {std::pair{&params.danger_phrase, &phrases.danger},
                             std::pair{&params.fault_phrase, &phrases.fault},
                             std::pair{&params.blind_phrase, &phrases.blind},
                             std::pair{&params.dark_phrase, &phrases.dark},
                             std::pair{&params.stall_phrase, &phrases.stall},
                             std::pair{&params.calibration_phrase, &phrases.calibration},
                             std::pair{&params.stairs_up_phrase, &phrases.stairs_up},
                             std::pair{&params.stairs_down_phrase, &phrases.stairs_down},
                             std::pair{&params.possible_stairs_phrase, &phrases.stairs_possible},
                             std::pair{&params.imu_lost_phrase, &phrases.imu_lost}}) {
      try {
        *out = synthesise_phrase(*text, params.language, params.sample_rate_hz);
      } catch (const AudioError& e) {
        logger.warning(std::string(e.what()) + "; that cue beeps only",
                       {{"PHRASE", *text}, {"LANGUAGE", params.language}});
      }
    }
  }
  AudioPath path;
  path.playback =
      std::make_unique<AlsaPlayback>(params.device, params.sample_rate_hz, params.period_ms);
  path.player = std::make_unique<AudioCuePlayer>(
      params, *path.playback, std::move(phrases),
      [&logger, device = params.device, on_working = std::move(on_working)](
          std::string_view message, bool working) {
        if (working) {
          logger.info("audio device back", {{"DEVICE", device}});
        } else {
          // The other cues keep working; the person must not trust a silent device: the
          // motors tell it (a notice).
          logger.error(message, {{"DEVICE", device}, {"FAULT", "audio"}});
        }
        if (on_working) {
          on_working(working);
        }
      });
  return path;
}

// The motors: their lines and the player on them. Lines that cannot be had are a startup
// error (the person must not believe in motors that will never run).
struct HapticPath {
  std::unique_ptr<GpiodMotorLines> lines;
  std::unique_ptr<HapticPlayer> player;
};

HapticPath make_haptics(const Config& config, Logger& logger) {
  HapticPath path;
  path.lines = std::make_unique<GpiodMotorLines>(config.haptics);
  path.player = std::make_unique<HapticPlayer>(
      config.haptics,
      PulseRange{config.dropoff.danger_distance_m, config.dropoff.warning_distance_m, 0.5,
                 config.arbiter.obstacle_distance_m},
      *path.lines, [&logger](std::string_view message) {
        logger.error(message, {{"FAULT", "haptics"}});
      });
  return path;
}

}  // namespace

void apply_process_settings(const Config& config) {
  // OpenCV's parallel_for_ would spread StereoBM over every core of a development machine;
  // the board has one, and timings must mean the same thing on both.
  cv::setNumThreads(config.runtime.opencv_threads);
}

namespace {

// How one pipeline run ended: its figures, and the config to run next after a reload.
struct RunEnd {
  PipelineStats stats;
  std::optional<Config> reload;
};

// The service's status line: what `systemctl status` shows a field tester.
std::string status_line(const AlertStage& alerts, double fps, bool live, bool streaming) {
  char text[160];
  std::snprintf(text, sizeof text, "%.1f frames/s, cue %s%s, %llu frames", fps,
                std::string(to_string(alerts.cue())).c_str(),
                live && !streaming ? ", cameras lost" : "",
                static_cast<unsigned long long>(alerts.reports()));
  return text;
}

RunEnd run_once(const Config& config, const RunOutputs& outputs, Logger& logger,
                ServiceNotifier& notifier, const ConfigReload& reload) {
  apply_process_settings(config);
  const StereoCalibration calibration = configured_calibration(config);
  // The alert stage is made after the source (it needs the outputs, which start only with
  // the pipeline); a loss at startup reaches it through streaming() below.
  // Device threads (capture, IMU, audio) are made before the alert stage and outlive it:
  // what they report goes through here, under a mutex, so that none calls into a stage
  // not yet made or already gone. The IMU's and the audio's losses are kept until it is
  // made (a camera missing at startup is found through streaming() below).
  struct DeviceReports {
    std::mutex mutex;
    AlertStage* alerts = nullptr;          // guarded by mutex
    bool lost[3] = {false, false, false};  // by Notice; guarded by mutex
    void device(Notice notice, bool lost_now) {
      std::lock_guard lock(mutex);
      lost[static_cast<int>(notice)] = lost_now;
      if (alerts != nullptr) {
        alerts->set_device_lost(notice, lost_now);
      }
    }
    void source(bool lost_now) {
      std::lock_guard lock(mutex);
      if (alerts != nullptr) {
        alerts->set_source_lost(lost_now);
      }
    }
  } devices;
  // A stop that came while starting (SIGTERM during a long recording's index, or while
  // speech is rendered) ends the start at the next step, cleanly, instead of after it.
  const auto stopped_while_starting = [&logger, &notifier] {
    const int signal = take_pending_stop_signal();
    if (signal != 0) {
      logger.info("stopping on signal", {{"SIGNAL", std::to_string(signal)}, {"STARTING", "1"}});
      notifier.stopping();
    }
    return signal != 0;
  };
  if (stopped_while_starting()) {
    return {};
  }
  ConfiguredSource frames =
      open_configured_source(config, logger, [&devices](bool lost) { devices.source(lost); });
  if (stopped_while_starting()) {
    return {};
  }
  // A live rig's IMU: its gyroscope rides on each frame to the ground tracker. Lost, the
  // floor is tracked by vision alone, and the user is told (a notice).
  const std::unique_ptr<ImuStream> imu = open_configured_imu(
      config, frames, logger, [&devices](bool lost) { devices.device(Notice::kImuLost, lost); });
  std::unique_ptr<ImuFrameSource> with_imu;
  if (imu) {
    with_imu = std::make_unique<ImuFrameSource>(
        *frames.source, *imu, parse_camera_axes(config.imu.camera_axes, nullptr).value());
  }
  FrameSource& source = with_imu ? *with_imu : *frames.source;
  if (source.frame_size() != calibration.image_size) {
    throw std::invalid_argument(
        frames.name + ": images are " + std::to_string(source.frame_size().width) + "x" +
        std::to_string(source.frame_size().height) + " but the calibration is for " +
        std::to_string(calibration.image_size.width) + "x" +
        std::to_string(calibration.image_size.height) +
        (is_depth_source(config.source.type)
             ? " (depth.width_px and depth.height_px, with the intrinsics at that size)"
             : ""));
  }
  AudioPath audio;
  if (outputs.audio && config.audio.enabled) {
    audio = make_audio(config.audio, logger,
                       [&devices](bool working) { devices.device(Notice::kAudioLost, !working); });
  }
  HapticPath haptics;
  const bool motors_configured = config.haptics.left_line >= 0 || config.haptics.centre_line >= 0 ||
                                 config.haptics.right_line >= 0;
  if (outputs.haptics && config.haptics.enabled && !motors_configured) {
    logger.warning(
        "haptics: no motor line configured (haptics.left_line, centre_line, "
        "right_line); cues are heard only");
  }
  if (outputs.haptics && config.haptics.enabled && motors_configured) {
    haptics = make_haptics(config, logger);  // lines that cannot be had: a startup error
  }
  if (stopped_while_starting()) {
    return {};
  }
  std::vector<CueOutput*> cue_outputs;
  for (CueOutput* output : {static_cast<CueOutput*>(audio.player.get()),
                            static_cast<CueOutput*>(haptics.player.get())}) {
    if (output != nullptr) {
      cue_outputs.push_back(output);
    }
  }
  AlertStage alerts(config.arbiter, logger, outputs.console, outputs.json, cue_outputs);
  {
    std::lock_guard lock(devices.mutex);
    for (const Notice notice : {Notice::kImuLost, Notice::kAudioLost}) {
      alerts.set_device_lost(notice, devices.lost[static_cast<int>(notice)]);
    }
    devices.alerts = &alerts;
  }
  // ... and they stop telling it before it goes, on every way out (a call under way is
  // waited for: the mutex).
  struct Unhook {
    DeviceReports& devices;
    ~Unhook() {
      std::lock_guard lock(devices.mutex);
      devices.alerts = nullptr;
    }
  } unhook{devices};
  if (frames.live() && !frames.streaming()) {
    alerts.set_source_lost(true);  // missing at startup: the user is told until they come
  }
  StereoPipeline pipeline(source, alerts, pipeline_params(config, calibration));
  if (stopped_while_starting()) {
    return {};
  }
  RowCorrectionKeeper corrections(config.state.row_correction_file,
                                  calibration_identity(calibration), logger);
  if (config.calibration_check.enabled && config.calibration_check.correct) {
    if (const std::optional<RowOffsetModel> kept = corrections.restore()) {
      // Never more than the check itself would correct: a file kept before a camera was
      // reseated, or edited, must not move the rows beyond the search's reach.
      if (kept->max_abs_px(calibration.image_size) <= config.calibration_check.max_correction_px) {
        pipeline.set_row_correction(*kept);
      } else {
        logger.warning("row correction not applied: beyond calibration_check.max_correction_px",
                       {{"FILE", corrections.path()}});
      }
    }
  }
  const DisparityRange& range = pipeline.matcher().range();
  const RectifiedGeometry& g = pipeline.geometry();
  logger.info(
      "pipeline ready",
      {{"SOURCE", frames.name},
       {"PAIRS", frames.replay_stats() ? std::to_string(frames.replay_stats()->pairs) : "live"},
       {"IMU", imu                                             ? config.imu.device
               : frames.replay && frames.replay->imu().present ? "recorded"
                                                               : "none"},
       {"WIDTH", std::to_string(g.size.width)},
       {"HEIGHT", std::to_string(g.size.height)},
       {"FOCAL_PX", std::to_string(g.fx_px)},
       {"BASELINE_M", std::to_string(g.baseline_m)},
       {"DISPARITY", std::to_string(range.min_disparity_px) + ".." +
                         std::to_string(range.min_disparity_px + range.num_disparities - 1)},
       {"BLOCK_PX", std::to_string(range.block_size_px)}});

  // The outputs start with the pipeline, not before: the audio stream's first sample and
  // the replay's first frame share one moment (setting up the stages can take seconds).
  if (audio.player) {
    audio.player->start();
  }
  if (haptics.player) {
    haptics.player->start();
  }
  alerts.start_clock(monotonic_ns());
  pipeline.start();
  const timespec poll{0, 50'000'000};
  RunEnd end;
  bool ready = false;
  bool stall_told = false;
  const auto stall_limit_ns = static_cast<std::int64_t>(config.runtime.stall_s * 1e9);
  std::int64_t status_ns = monotonic_ns();
  std::uint64_t status_reports = 0;
  while (!pipeline.finished()) {
    const int signal = wait_stop_signal(poll);
    if (signal == SIGINT || signal == SIGTERM) {
      logger.info("stopping on signal", {{"SIGNAL", std::to_string(signal)}});
      notifier.stopping();
      pipeline.stop();
      break;
    }
    if (signal == SIGHUP) {
      // A file that does not load is refused and the running config kept: the user goes on
      // being warned, and the log says what is wrong with the file, where.
      if (!reload) {
        logger.warning("SIGHUP: no configuration file to reload");
      } else {
        notifier.reloading();
        try {
          end.reload = reload();
          logger.info("reloading the configuration");
          pipeline.stop();
          break;
        } catch (const std::exception& e) {
          logger.error(
              std::string("reload refused, the running configuration is kept: ") + e.what(),
              {{"FAULT", "config"}});
          notifier.ready();
        }
      }
    }
    const std::int64_t now = monotonic_ns();
    if (!ready && alerts.reports() > 0) {
      ready = true;
      notifier.ready();  // the first frame pair is through every stage
      logger.info("ready", {{"SOURCE", frames.name}});
    }
    // The watchdog is fed only while no stage is stuck on one frame; systemd restarts a
    // service whose pings stop (WatchdogSec=).
    if (const std::optional<StageStall> stall = pipeline.stalled(now, stall_limit_ns)) {
      if (!stall_told) {
        stall_told = true;
        logger.error("stage " + std::string(to_string(stall->stage)) + " stalled for " +
                         std::to_string(stall->busy_s) + " s: watchdog pings stopped",
                     {{"FAULT", "stall"}, {"STAGE", std::string(to_string(stall->stage))}});
      }
    } else {
      stall_told = false;
      notifier.watchdog(now);
    }
    if (now - status_ns >= 1'000'000'000) {
      const std::uint64_t reports = alerts.reports();
      const double fps = static_cast<double>(reports - status_reports) * 1e9 /
                         static_cast<double>(now - status_ns);
      notifier.status(status_line(alerts, fps, frames.live(), frames.streaming()));
      status_ns = now, status_reports = reports;
      corrections.update(alerts.calibration(), now);
    }
  }
  pipeline.wait();
  corrections.flush(alerts.calibration());
  if (audio.player) {
    audio.player->stop();
    const LatencySummary latency = audio.player->latency();
    logger.info("audio stopped", {{"SOUNDS", std::to_string(audio.player->sounds_started())},
                                  {"CUE_TO_SOUND_MEDIAN_MS", std::to_string(latency.median_ms)},
                                  {"CUE_TO_SOUND_P99_MS", std::to_string(latency.p99_ms)}});
  }
  if (haptics.player) {
    haptics.player->stop();
    const LatencySummary latency = haptics.player->latency();
    logger.info("haptics stopped", {{"REALTIME", haptics.player->realtime() ? "yes" : "no"},
                                    {"CUE_TO_EDGE_MEDIAN_MS", std::to_string(latency.median_ms)},
                                    {"CUE_TO_EDGE_P99_MS", std::to_string(latency.p99_ms)}});
  }
  const PipelineStats stats = pipeline.stats();
  std::uint64_t unpaired = 0;
  std::uint64_t skipped = 0;
  if (const ReplayStats* replay_stats = frames.replay_stats()) {
    const ReplayStats& replay = *replay_stats;
    unpaired = replay.unpaired_left + replay.unpaired_right;
    skipped = replay.skipped_frames + replay.rejected_rows;
  } else {
    const CaptureStats& capture = *frames.capture_stats();
    unpaired = capture.unpaired.load();
    skipped = capture.corrupt.load();
    logger.info("cameras stopped",
                {{"PAIRS", std::to_string(capture.delivered.load())},
                 {"SUPERSEDED", std::to_string(capture.superseded.load())},
                 {"DRIVER_DROPPED", std::to_string(capture.driver_dropped.load())},
                 {"LOSSES", std::to_string(capture.losses.load())},
                 {"REOPENS", std::to_string(capture.reopens.load())}});
  }
  logger.info(
      "pipeline stopped",
      {{"FRAMES", std::to_string(stats.frames_reported)},
       {"DROPPED", std::to_string(stats.dropped_before_match + stats.dropped_before_perceive +
                                  stats.dropped_before_alert)},
       {"UNPAIRED", std::to_string(unpaired)},
       {"SKIPPED", std::to_string(skipped)},
       {"CUE_CHANGES", std::to_string(alerts.cue_changes())},
       {"GROUND_LOST_S", std::to_string(alerts.ground_lost_s())}});
  end.stats = stats;
  return end;
}

}  // namespace

PipelineStats run_service(const Config& config, const RunOutputs& outputs, Logger& logger,
                          const ConfigReload& reload) {
  ServiceNotifier notifier;
  Config running = config;
  // The configuration before the last reload: a file that loads but cannot run (a
  // calibration that does not fit, a GPIO line that is not there, a format the camera
  // refuses) is found only when the pipeline is rebuilt, after the old one stopped. The
  // service then goes back to the one that ran, rather than exit and be restarted on the
  // same file until systemd gives up.
  std::optional<Config> before_reload;
  for (;;) {
    RunEnd end;
    try {
      end = run_once(running, outputs, logger, notifier, reload);
    } catch (const std::exception& e) {
      if (!before_reload) {
        throw;
      }
      logger.error(std::string("the reloaded configuration cannot run, the one before is "
                               "restored: ") +
                       e.what(),
                   {{"FAULT", "config"}});
      running = *before_reload;
      before_reload.reset();
      continue;
    }
    if (!end.reload) {
      return end.stats;
    }
    before_reload = running;
    running = *end.reload;
  }
}

}  // namespace stepguard
