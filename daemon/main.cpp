// stepguard: one binary, several verbs, one library underneath.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

#include "config/config_error.h"
#include "config/config_loader.h"
#include "config/config_render.h"
#include "daemon/cli_checks.h"
#include "daemon/configured_source.h"
#include "daemon/logger.h"
#include "daemon/service.h"
#include "daemon/tools/bench.h"
#include "daemon/tools/calibrate.h"
#include "daemon/tools/calibration_check.h"
#include "daemon/tools/eval.h"
#include "daemon/tools/record.h"
#include "daemon/tools/stage_bench.h"
#include "daemon/tools/train.h"
#include "drivers/file_io.h"

namespace stepguard {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDefaultConfig = "/etc/stepguard/stepguard.yaml";

// Options every pipeline verb shares.
struct CommonOptions {
  std::vector<std::string> config_files;
  std::vector<std::string> overrides;
  std::string log_level;
};

void add_common(CLI::App& verb, CommonOptions& common, bool config_required_default) {
  verb.add_option("-c,--config", common.config_files,
                  (config_required_default
                       ? "configuration file (default " + std::string(kDefaultConfig) + ")"
                       : std::string("configuration file (default: built-in defaults)")) +
                      "; repeat to layer files, later keys win")
      ->allow_extra_args(false);
  verb.add_option("--set", common.overrides,
                  "override one parameter, e.g. --set mount.tilt_deg=35 (repeatable)")
      ->allow_extra_args(false);
  verb.add_option("--log-level", common.log_level, "debug, info, warning or error")
      ->check(CLI::IsMember({"debug", "info", "warning", "error"}));
}

Config load(const CommonOptions& common, bool use_default_file) {
  Config config;
  for (const std::string& file : common.config_files) {
    config = load_config_file(file, config);
  }
  if (common.config_files.empty() && use_default_file) {
    config = load_config_file(kDefaultConfig);
  }
  apply_overrides(config, common.overrides);
  if (!common.log_level.empty()) {
    apply_override(config, "log.level=" + common.log_level);
  }
  validate(config, "command line");
  return config;
}

int main_with_exceptions(int argc, char** argv) {
  // The stop signals were blocked before main (block_early below); the verbs that take
  // none get them back once the command line is parsed.
  CLI::App app{"stepguard: warns of descending stairs, curbs and drop-offs from a stereo camera"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "stepguard " STEPGUARD_VERSION);

  CommonOptions common;
  // run
  CLI::App* run = app.add_subcommand("run", "run the service with the source its config names");
  add_common(*run, common, true);

  // record
  RecordRequest record_request;
  CLI::App* record =
      app.add_subcommand("record",
                         "record the source the config names (live cameras, or a recording) in the "
                         "EuRoC layout");
  add_common(*record, common, false);
  record->add_option("out", record_request.out_dir, "folder to write (created; mav0/ inside)")
      ->required();
  record->add_option("--frames", record_request.max_pairs, "stop after N pairs (default: none)")
      ->check(number_in(0, 1e15));
  record
      ->add_option("--seconds", record_request.max_seconds,
                   "stop after S seconds (default: at the source's end, or SIGINT)")
      ->check(number_in(0, 1e9));
  record
      ->add_option("--queue", record_request.queue_frames,
                   "pairs that may wait for the writer before new ones are dropped")
      ->check(number_in(1, 256));

  // replay
  std::string recording, calibration, json_path;
  bool fast = false, quiet = false, loop = false;
  double camera_height_m = 0.0, tilt_deg = -1.0;
  int width = 0, height = 0;
  CLI::App* replay =
      app.add_subcommand("replay", "run the pipeline on a recording, printing the cues it gives");
  add_common(*replay, common, false);
  replay
      ->add_option("recording", recording,
                   "recording folder (EuRoC layout, holds mav0/; or TUM RGB-D, holds depth.txt)")
      ->required()
      ->check(CLI::ExistingDirectory);
  replay->add_flag("--fast", fast, "as fast as possible, every frame scored (default: paced)");
  replay->add_flag("--loop", loop, "start the recording again at its end");
  replay->add_option("--json", json_path, "write one JSON line per frame to FILE ('-' = stdout)");
  replay
      ->add_option("--calibration", calibration,
                   "stereo calibration file (default: the recording's sensor.yaml)")
      ->check(CLI::ExistingFile);
  // Each sets its configuration key, checked against that key's declared range.
  const CLI::Option* camera_height_given =
      replay->add_option("--camera-height", camera_height_m, "camera height above the floor, m")
          ->check(number_of("mount.camera_height_m"));
  const CLI::Option* tilt_given =
      replay->add_option("--tilt", tilt_deg, "camera tilt below the horizontal, degrees")
          ->check(number_of("mount.tilt_deg"));
  const CLI::Option* width_given = replay->add_option("--width", width, "working width, px")
                                       ->check(number_of("rectifier.width_px"));
  const CLI::Option* height_given = replay->add_option("--height", height, "working height, px")
                                        ->check(number_of("rectifier.height_px"));
  replay->add_flag("-q,--quiet", quiet, "do not print cue changes");
  bool replay_audio = false, replay_haptics = false;
  replay->add_flag("--haptics", replay_haptics,
                   "drive the motors on haptics.chip as the service does (off by default for a "
                   "replay)");
  replay->add_flag("--audio", replay_audio,
                   "play the cues through audio.device as the service does (off by default for "
                   "a replay)");

  // check-config
  std::string check_file;
  bool print_defaults = false, print_reference = false, print_man = false, as_service = false;
  CLI::App* check = app.add_subcommand("check-config", "validate a configuration file and exit");
  check->add_option("file", check_file, "configuration file");
  check->add_flag("--print-defaults", print_defaults,
                  "print the default configuration (the shipped stepguard.yaml)");
  check->add_flag("--print-reference", print_reference,
                  "print the parameter reference (docs/configuration.md)");
  check->add_flag("--service", as_service,
                  "also what `stepguard run` needs to start: a recording to replay, or a "
                  "calibration for live cameras (the unit's ExecReload checks this way)");
  check->add_flag("--print-man", print_man,
                  "print the stepguard.yaml(5) manual page in roff (docs/stepguard.yaml.5)");

  // bench
  std::string bench_recording;
  BenchRequest bench_request;
  std::vector<std::string> resolutions;
  CLI::App* bench = app.add_subcommand(
      "bench", "measure frames/s, stage latencies, dropped frames and peak RSS on a recording");
  add_common(*bench, common, false);
  bench->add_option("recording", bench_recording, "recording folder (EuRoC layout)")
      ->required()
      ->check(CLI::ExistingDirectory);
  bench
      ->add_option("--resolution", resolutions,
                   "WxH to measure (repeatable; default "
                   "102x76 320x240 640x480)")
      ->allow_extra_args(false);
  bench->add_option("--frames", bench_request.fast_frames, "frames of the fast pass (0 = all)")
      ->check(number_in(0, 1e12));
  bench
      ->add_option("--audio-cues", bench_request.audio_cues,
                   "then play N cue changes through audio.device and measure the delay from "
                   "each to its first sample out")
      ->check(number_in(0, 1e6));
  bench
      ->add_option("--haptic-cues", bench_request.haptic_cues,
                   "then play N cue changes on the motors (haptics.chip and lines) and measure "
                   "the delay from each to its first line edge")
      ->check(number_in(0, 1e6));
  bench
      ->add_option("--paced-frames", bench_request.paced_frames,
                   "frames of the paced pass (0 = skip it)")
      ->check(number_in(0, 1e12));
  bool bench_stages = false;
  std::vector<std::string> bench_engines;
  bench->add_flag("--stages", bench_stages,
                  "instead: time rectify, match, ground, classify, obstacles, free path and "
                  "stairs on one thread, frames in memory, against their budgets on the board, "
                  "per resolution (default 102x76 160x120 320x240 640x480) and matcher "
                  "engine; --frames is then the frames read (default 60)");
  bench
      ->add_option("--engine", bench_engines,
                   "with --stages: matcher engine to measure (repeatable; default guided-bm "
                   "opencv-bm opencv-sgbm)")
      ->check(CLI::IsMember({"guided-bm", "opencv-bm", "opencv-sgbm"}))
      ->allow_extra_args(false);

  double bench_board_factor = -1.0;
  bench
      ->add_option("--board-factor", bench_board_factor,
                   "with --stages: how many times slower the board is than this machine; each "
                   "stage's p99 times it is held to its budget on the board, and the exit status "
                   "is 1 when one is over (default 1 on the board, none elsewhere)")
      ->check(number_in(1e-3, 1e9));

  // Repeatable options take one value per occurrence (allow_extra_args(false)), so
  // that a positional after them is not swallowed as another value.

  // eval
  EvalRequest eval_request;
  CLI::App* eval = app.add_subcommand(
      "eval", "score the drop-off warnings of labelled recordings with the paper's measures");
  add_common(*eval, common, false);
  eval->add_option("recordings", eval_request.sequences,
                   "labelled recordings (labels.csv beside mav0/), one scene each")
      ->check(CLI::ExistingDirectory);
  eval->add_option("--pair", eval_request.pairs,
                   "score the matcher on a rectified pair with ground truth: "
                   "LEFT,RIGHT,GROUND_TRUTH,SCALE (disparity = value / SCALE; repeatable)")
      ->allow_extra_args(false);
  eval->add_option("--json", eval_request.json_path,
                   "write the results as JSON to FILE ('-' = stdout)");
  eval->add_option("--resolution", eval_request.resolutions,
                   "run the resolution study instead: the scenes at each WxH (repeatable, e.g. "
                   "640x480 320x240 160x120 102x76 51x38), pooled measures and per-frame cost")
      ->allow_extra_args(false);
  eval->add_option("--report", eval_request.report_dir,
                   "write an HTML report to DIR/index.html: ROC and precision-recall curves, "
                   "accuracy against threshold, confusion matrices, the resolution study and "
                   "the worst frames (self-contained, viewable offline)");
  eval->add_option("--group", eval_request.groups,
                   "a group of scenes, NAME=DIR[,DIR...] (repeatable): figures per group")
      ->allow_extra_args(false);
  eval->add_option("--impaired", eval_request.impaired,
                   "walks through an impaired rig, AXIS/SEVERITY[/LABEL]=DIR[,DIR...] "
                   "(repeatable): the robustness matrix, one row per AXIS, one column per "
                   "SEVERITY (scripts/robustness renders and passes them)")
      ->allow_extra_args(false);
  eval->add_option("--write-disparity", eval_request.write_disparity_dir,
                   "write each --pair's disparity to DIR as a 16-bit PNG of disparity x 256");
  eval->add_option("--matrix-resolution", eval_request.matrix_resolutions,
                   "a working resolution WxH for the robustness matrix (repeatable; default: "
                   "the configured one)")
      ->allow_extra_args(false);
  int eval_width = 0, eval_height = 0;
  eval->add_option("--width", eval_width, "working width, px")
      ->check(number_of("rectifier.width_px"));
  eval->add_option("--height", eval_height, "working height, px")
      ->check(number_of("rectifier.height_px"));

  // train
  TrainRequest train_request;
  CLI::App* train = app.add_subcommand(
      "train", "search the drop-off thresholds with leave-one-scene-out cross-validation");
  add_common(*train, common, false);
  train
      ->add_option("recordings", train_request.sequences,
                   "labelled recordings, one scene each (at least two)")
      ->check(CLI::ExistingDirectory);
  train
      ->add_option("--group", train_request.groups,
                   "a group of scenes, NAME=DIR[,DIR...] (repeatable): cross-validation inside "
                   "each group, as the paper does")
      ->allow_extra_args(false);
  train
      ->add_option("--criterion", train_request.criterion,
                   "what each band's classifier maximises: accuracy (the paper's) or balanced")
      ->check(CLI::IsMember({"accuracy", "balanced"}));
  train->add_option("--write", train_request.write_path,
                    "write the trained thresholds as a config overlay to FILE");

  // calibrate
  CLI::App* calibrate = app.add_subcommand(
      "calibrate", "calibrate the stereo rig (stereo) or its mount over the floor (mount)");
  calibrate->require_subcommand(1);
  StereoCalibrateRequest stereo_request;
  std::string stereo_board = "9x6";
  CLI::App* calibrate_stereo = calibrate->add_subcommand(
      "stereo", "calibrate the stereo pair from chessboard views and write the calibration file");
  add_common(*calibrate_stereo, common, false);
  calibrate_stereo
      ->add_option("input", stereo_request.input,
                   "folder of leftNAME/rightNAME images (jpg, png, pgm), or an EuRoC recording "
                   "(holds mav0/)")
      ->check(CLI::ExistingDirectory);
  calibrate_stereo->add_flag("--live", stereo_request.live,
                             "take the views from the cameras of the config's camera section "
                             "(default config " +
                                 std::string(kDefaultConfig) + ")");
  calibrate_stereo->add_option("--board", stereo_board,
                               "inner corners of the chessboard, COLSxROWS (default 9x6)");
  calibrate_stereo
      ->add_option("--square-mm", stereo_request.square_mm,
                   "side of one chessboard square, mm (the baseline is written in metres)")
      ->required()
      ->check(number_in(0.1, 1000));
  calibrate_stereo
      ->add_option("--every", stereo_request.every_s,
                   "recordings and --live: one view at most every S seconds (default 2)")
      ->check(number_in(0, 3600));
  calibrate_stereo
      ->add_option(
          "--views", stereo_request.views,
          "recordings and --live: stop after N views with the board in both images (default 20; "
          "0 = a recording's end)")
      ->check(number_in(0, 100000));
  calibrate_stereo
      ->add_option("--reject-outliers", stereo_request.outlier_factor,
                   "reject views whose stereo RMS exceeds F x the median (and 0.5 px), then "
                   "solve again (default 0: keep every view)")
      ->check(number_in(0, 1000));
  calibrate_stereo->add_flag("--refine-intrinsics", stereo_request.refine_intrinsics,
                             "refine both cameras' intrinsics with R and T in stereoCalibrate "
                             "(default: intrinsics fixed from each camera's own calibration)");
  calibrate_stereo->add_flag("--rational", stereo_request.rational,
                             "rational distortion model k1..k6 (default k1, k2, p1, p2, k3)");
  calibrate_stereo->add_option("--write", stereo_request.write_path,
                               "write the calibration (K1, D1, K2, D2, R, T in m) to FILE");
  MountCalibrateRequest mount_request;
  CLI::App* calibrate_mount = calibrate->add_subcommand(
      "mount",
      "measure camera height, tilt and roll over the floor from a recording made "
      "standing still, and write them as a config overlay");
  add_common(*calibrate_mount, common, false);
  calibrate_mount
      ->add_option("recording", mount_request.recording,
                   "recording folder (EuRoC layout) of open flat floor, the rig held still")
      ->required()
      ->check(CLI::ExistingDirectory);
  calibrate_mount
      ->add_option("--calibration", mount_request.calibration,
                   "stereo calibration file (default: source.calibration_file, else the "
                   "recording's sensor.yaml)")
      ->check(CLI::ExistingFile);
  calibrate_mount
      ->add_option("--frames", mount_request.max_frames, "fit the first N frames (default 0: all)")
      ->check(number_in(0, 1e9));
  calibrate_mount->add_option("--write", mount_request.write_path,
                              "write mount.camera_height_m, tilt_deg and roll_deg as a config "
                              "overlay to FILE (-c site.yaml -c FILE)");

  CalibrationCheckRequest check_request;
  CLI::App* calibrate_check = calibrate->add_subcommand(
      "check",
      "run the online calibration check over recordings and print its figures, look by look; "
      "with --faults, the table of calibrations made wrong on purpose");
  add_common(*calibrate_check, common, false);
  calibrate_check
      ->add_option("recordings", check_request.recordings,
                   "recording folders (EuRoC layout; labelled ones with --faults)")
      ->required()
      ->check(CLI::ExistingDirectory);
  calibrate_check
      ->add_option("--calibration", check_request.calibration,
                   "stereo calibration file (default: source.calibration_file, else the "
                   "recording's sensor.yaml)")
      ->check(CLI::ExistingFile);
  calibrate_check
      ->add_option("--frames", check_request.max_frames,
                   "check the first N frames (default 0: all)")
      ->check(number_in(0, 1e9));
  calibrate_check->add_flag(
      "--faults", check_request.faults,
      "replay each recording with its calibration made wrong by known amounts (row offsets, "
      "rotations about the baseline, focal mismatches) and tabulate what the check measured, "
      "corrected and told; exit 1 if a case misses the bar");

  if (const std::string_view verb = unknown_verb(app, argc, argv); !verb.empty()) {
    std::fprintf(stderr,
                 "stepguard: '%.*s' is no verb: run, replay, record, check-config, bench, eval, "
                 "train or calibrate (stepguard --help)\n",
                 static_cast<int>(verb.size()), verb.data());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end with 0; a usage error with 2, as a configuration error does
    // (CLI11's own codes, 101 to 116, mean nothing to a shell or to systemd).
    return app.exit(e) == 0 ? 0 : 2;
  }

  // bench measures and ends; Ctrl-C ends it at once, as it does the offline verbs.
  const bool takes_signals = run->parsed() || replay->parsed() || record->parsed();
  if (!takes_signals) {
    unblock_stop_signals();
  }

  if (check->parsed()) {
    if (print_defaults || print_reference || print_man) {
      const std::string text = print_defaults    ? render_default_yaml()
                               : print_reference ? render_reference_markdown()
                                                 : render_manual_page();
      std::fputs(text.c_str(), stdout);
      return 0;
    }
    if (check_file.empty()) {
      std::fprintf(stderr, "stepguard check-config: name a file, or --print-defaults\n");
      return 2;
    }
    const Config checked = load_config_file(check_file);
    if (as_service) {
      check_source_config(checked, check_file);
      configured_calibration(checked);  // the calibration (or recording) must read
    }
    std::printf("%s: valid\n", check_file.c_str());
    return 0;
  }

  if (eval->parsed()) {
    if (eval_request.sequences.empty() && eval_request.pairs.empty() &&
        eval_request.groups.empty() && eval_request.impaired.empty()) {
      std::fprintf(stderr,
                   "stepguard eval: name labelled recordings, --group, --pair or --impaired\n");
      return 2;
    }
    Config config = load(common, false);
    if (eval_width > 0) {
      apply_override(config, "rectifier.width_px=" + std::to_string(eval_width));
    }
    if (eval_height > 0) {
      apply_override(config, "rectifier.height_px=" + std::to_string(eval_height));
    }
    eval_request.command = "stepguard";
    for (int i = 1; i < argc; ++i) {
      eval_request.command += std::string(" ") + argv[i];
    }
    return run_eval(config, eval_request);
  }

  if (train->parsed()) {
    return run_train(load(common, false), train_request);
  }

  if (calibrate_stereo->parsed()) {
    if (stereo_request.live == !stereo_request.input.empty()) {
      std::fprintf(stderr, "stepguard calibrate stereo: name a folder or a recording, or --live\n");
      return 2;
    }
    int cols = 0, rows = 0;
    char end = 0;
    if (std::sscanf(stereo_board.c_str(), "%dx%d%c", &cols, &rows, &end) != 2) {
      std::fprintf(stderr, "stepguard calibrate stereo: --board %s: expected COLSxROWS, e.g. 9x6\n",
                   stereo_board.c_str());
      return 2;
    }
    stereo_request.board = {cols, rows};
    return run_calibrate_stereo(load(common, stereo_request.live), stereo_request);
  }
  if (calibrate_mount->parsed()) {
    return run_calibrate_mount(load(common, false), mount_request);
  }
  if (calibrate_check->parsed()) {
    return run_calibrate_check(load(common, false), check_request);
  }

  if (record->parsed()) {
    Config config = load(common, false);
    Logger logger(config.log.level);
    const RecordStats stats = record_session(config, record_request, logger);
    return stats.written > 0 || stats.captured == 0 ? 0 : 1;
  }
  if (bench->parsed()) {
    Config config = load(common, false);
    config.source.path = bench_recording;
    bench_request.resolutions.clear();
    for (const std::string& r : resolutions) {
      int w = 0, h = 0;
      if (std::sscanf(r.c_str(), "%dx%d", &w, &h) != 2 || w <= 0 || h <= 0) {
        std::fprintf(stderr, "stepguard bench: --resolution %s: expected WxH\n", r.c_str());
        return 2;
      }
      bench_request.resolutions.emplace_back(w, h);
    }
    if (bench_stages) {
      StageBenchRequest stage_request;
      if (!bench_request.resolutions.empty()) {
        stage_request.resolutions = bench_request.resolutions;
      }
      if (bench_request.fast_frames > 0) {
        stage_request.frames = bench_request.fast_frames;
      }
      if (bench_board_factor > 0.0) {
        stage_request.board_factor = bench_board_factor;
      }
      if (!bench_engines.empty()) {
        stage_request.engines.clear();
        for (const std::string& e : bench_engines) {
          stage_request.engines.push_back(e == "guided-bm"   ? MatcherEngine::kGuidedBm
                                          : e == "opencv-bm" ? MatcherEngine::kOpenCvBm
                                                             : MatcherEngine::kOpenCvSgbm);
        }
      }
      return run_stage_bench(config, stage_request);
    }
    if (bench_request.resolutions.empty()) {
      bench_request.resolutions = BenchRequest{}.resolutions;
    }
    return run_bench(config, bench_request);
  }

  Config config = load(common, run->parsed());
  std::FILE* json = nullptr;
  std::unique_ptr<OutputFile> json_file;
  if (replay->parsed()) {
    config.source.path = recording;
    // A folder holding only a TUM RGB-D sequence is a depth camera's; one holding both
    // layouts (a generated walk) plays as the config says.
    if (!fs::exists(fs::path(recording) / "mav0") &&
        fs::exists(fs::path(recording) / "depth.txt")) {
      config.source.type = SourceType::kTumRgbd;
    } else if (config.source.type != SourceType::kTumRgbd) {
      config.source.type = SourceType::kReplay;
    }
    config.source.realtime = !fast;
    config.source.loop = loop;
    if (!calibration.empty()) {
      config.source.calibration_file = calibration;
    }
    if (*camera_height_given) {
      apply_override(config, "mount.camera_height_m=" + std::to_string(camera_height_m));
    }
    if (*tilt_given) {
      apply_override(config, "mount.tilt_deg=" + std::to_string(tilt_deg));
    }
    if (*width_given) {
      apply_override(config, "rectifier.width_px=" + std::to_string(width));
    }
    if (*height_given) {
      apply_override(config, "rectifier.height_px=" + std::to_string(height));
    }
    if (!json_path.empty()) {
      // Written whole at the end (or to stdout as it goes), every write checked.
      json_file = std::make_unique<OutputFile>(json_path);
      json = json_file->stream();
    }
  }
  Logger logger(config.log.level);
  RunOutputs outputs;
  outputs.console = replay->parsed() && !quiet && json != stdout ? stdout : nullptr;
  outputs.json = json;
  outputs.audio = run->parsed() || replay_audio;
  outputs.haptics = run->parsed() || replay_haptics;
  // The service reloads its files and command-line overrides on SIGHUP (systemctl reload).
  ConfigReload reload;
  if (run->parsed()) {
    // The file a source problem is told against: the last one layered (its keys win).
    const std::string file =
        common.config_files.empty() ? std::string(kDefaultConfig) : common.config_files.back();
    check_source_config(config, file);
    reload = [&common, file] {
      Config reloaded = load(common, true);
      check_source_config(reloaded, file);
      return reloaded;
    };
  }
  run_service(config, outputs, logger, reload);
  if (json_file) {
    json_file->finish();
  }
  return 0;
}

}  // namespace
}  // namespace stepguard

namespace {

// Ends the process once every file is closed and every thread joined, without the
// libraries' exit handlers: libcamera's unloads modules at exit, and when that meets
// liblttng-ust's threads still starting (a run stopped within moments of its start) the
// loader's lock is never released and the process hangs in exit. The leak check, an exit
// handler, is run first.
[[noreturn]] void end_process(int status) {
  std::fflush(nullptr);
#if defined(__SANITIZE_ADDRESS__)
  __lsan_do_leak_check();
#endif
  std::_Exit(status);
}

// First of all, before the shared libraries' constructors (liblttng-ust's, pulled in by
// libcamera, start threads) and before main: a SIGTERM, SIGINT or SIGHUP at any moment of
// startup stays pending until the service takes it (a clean stop, or a reload once
// running). The loader runs the executable's .preinit_array before any library's
// initialiser; the sanitizers' runtimes put theirs ahead of it.
void block_early(int /*argc*/, char** /*argv*/, char** /*envp*/) {
  stepguard::block_stop_signals();
}
using PreinitFunction = void (*)(int, char**, char**);
[[gnu::section(".preinit_array"), gnu::used]] const PreinitFunction block_early_entry =
    &block_early;

int run_main(int argc, char** argv) {
  try {
    return stepguard::main_with_exceptions(argc, argv);
  } catch (const stepguard::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stepguard: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  end_process(run_main(argc, argv));
}
