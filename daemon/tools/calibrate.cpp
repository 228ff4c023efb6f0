#include "daemon/tools/calibrate.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <utility>

#include <unistd.h>

#include "config/config_loader.h"
#include "daemon/configured_source.h"
#include "daemon/logger.h"
#include "daemon/service.h"
#include "drivers/calibration_io.h"
#include "drivers/file_io.h"
#include "drivers/jpeg_file.h"
#include "drivers/replay_source.h"
#include "pipeline/runtime/disparity_frame.h"
#include "pipeline/runtime/stereo_frame.h"
#include "pipeline/runtime/stereo_stages.h"

namespace stepguard {

namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

std::string size_text(cv::Size size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

bool is_picture(const fs::path& path) {
  const std::string ext = lower(path.extension().string());
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".pgm" || ext == ".ppm";
}

// Where the board was missing, in words naming the files.
std::string missing_board(bool left_found, bool right_found, const std::string& left,
                          const std::string& right, cv::Size board) {
  const std::string what = "chessboard (" + size_text(board) + " inner corners) not found in ";
  if (!left_found && !right_found) {
    return what + left + " nor " + right;
  }
  return what + (left_found ? right : left);
}

double rotation_deg(const cv::Matx33d& R) {
  cv::Vec3d axis_angle;
  cv::Rodrigues(R, axis_angle);
  return cv::norm(axis_angle) * 180.0 / kPi;
}

void print_camera(std::FILE* out, const char* side, const CameraModel& camera, double rms) {
  std::fprintf(out, "%s camera: RMS %.3f px (calibrateCamera); fx %.2f fy %.2f cx %.2f cy %.2f px;",
               side, rms, camera.K(0, 0), camera.K(1, 1), camera.K(0, 2), camera.K(1, 2));
  std::fprintf(out, " D [");
  for (std::size_t i = 0; i < camera.D.size(); ++i) {
    std::fprintf(out, "%s%.4f", i ? " " : "", camera.D[i]);
  }
  std::fprintf(out, "]\n");
}

// What the input gave, before the solve (which may refuse too few views).
void print_collected(std::FILE* out, const CollectedViews& collected,
                     const StereoCalibratorParams& params, const std::string& source) {
  std::fprintf(out,
               "stepguard calibrate stereo: %s: %zu views with the %s board (%.1f mm squares) "
               "in both images, %zu rejected, %s images\n",
               source.c_str(), collected.views.size(),
               size_text(params.board.inner_corners).c_str(), params.board.square_m * 1000.0,
               collected.rejected.size(), size_text(collected.image_size).c_str());
  for (const RejectedView& v : collected.rejected) {
    std::fprintf(out, "  rejected %s: %s\n", v.name.c_str(), v.reason.c_str());
  }
  if (collected.frames_without_board > 0) {
    std::fprintf(out, "  %d frames checked without the board in both images\n",
                 collected.frames_without_board);
  }
}

void print_result(std::FILE* out, const StereoCalibratorResult& r,
                  const StereoCalibratorParams& params) {
  std::fprintf(out,
               "%d views in the solve; per view, RMS reprojection error and rectified row "
               "error |y_l - y_r|:\n",
               r.used_views);
  std::fprintf(out, "  %-36s %9s %9s %9s %9s\n", "view", "left px", "right px", "row mean",
               "row max");
  for (const ViewCalibrationError& v : r.views) {
    std::fprintf(out, "  %-36s %9.3f %9.3f %9.3f %9.3f%s\n", v.name.c_str(), v.left_rms_px,
                 v.right_rms_px, v.row_mean_px, v.row_max_px, v.rejected ? "  rejected" : "");
    if (v.rejected) {
      std::fprintf(out, "  rejected %s: %s\n", v.name.c_str(), v.reason.c_str());
    }
  }
  print_camera(out, "left ", r.calibration.left, r.left_rms_px);
  print_camera(out, "right", r.calibration.right, r.right_rms_px);
  const cv::Vec3d T = r.calibration.T * 1000.0;
  std::fprintf(out, "stereo RMS %.3f px (stereoCalibrate, %s)\n", r.stereo_rms_px,
               params.refine_intrinsics ? "intrinsics refined jointly" : "intrinsics fixed");
  std::fprintf(out, "baseline %.2f mm, T [%.2f %.2f %.2f] mm, R turns %.3f deg\n",
               r.baseline_m * 1000.0, T[0], T[1], T[2], rotation_deg(r.calibration.R));
  std::fprintf(out,
               "rectified: f %.2f px, principal point (%.2f, %.2f); row error |y_l - y_r| "
               "mean %.3f px, max %.3f px\n",
               r.P1(0, 0), r.P1(0, 2), r.P1(1, 2), r.row_mean_px, r.row_max_px);
}

StereoCalibratorParams calibrator_params(const StereoCalibrateRequest& request) {
  if (!(request.square_mm > 0.0)) {
    throw std::invalid_argument("--square-mm: the side of one square must be above 0 mm");
  }
  if (request.board.width < 2 || request.board.height < 2) {
    throw std::invalid_argument("--board " + size_text(request.board) +
                                ": a board needs at least 2x2 inner corners");
  }
  StereoCalibratorParams params;
  params.board.inner_corners = request.board;
  params.board.square_m = request.square_mm / 1000.0;  // T comes out in the board's unit
  params.camera_flags = request.rational ? cv::CALIB_RATIONAL_MODEL : 0;
  params.refine_intrinsics = request.refine_intrinsics;
  params.outlier_factor = request.outlier_factor;
  return params;
}

}  // namespace

std::vector<ImageFilePair> find_image_pairs(const std::string& dir,
                                            std::vector<RejectedView>& unmatched) {
  std::map<std::string, std::string> left, right;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    const fs::path& path = entry.path();
    if (!entry.is_regular_file() || !is_picture(path)) {
      continue;
    }
    const std::string stem = lower(path.stem().string());
    if (stem.starts_with("left")) {
      left[stem.substr(4)] = path.string();
    } else if (stem.starts_with("right")) {
      right[stem.substr(5)] = path.string();
    }
  }
  if (ec) {
    throw std::runtime_error(dir + ": cannot list the folder: " + ec.message());
  }
  std::vector<ImageFilePair> pairs;
  for (const auto& [name, path] : left) {
    const auto partner = right.find(name);
    if (partner == right.end()) {
      unmatched.push_back({fs::path(path).filename().string(), "no right" + name + ".* beside it"});
    } else {
      pairs.push_back({name, path, partner->second});
    }
  }
  for (const auto& [name, path] : right) {
    if (left.count(name) == 0) {
      unmatched.push_back({fs::path(path).filename().string(), "no left" + name + ".* beside it"});
    }
  }
  return pairs;
}

CollectedViews collect_folder_views(const std::string& dir,
                                    const ChessboardDetectionParams& detection) {
  CollectedViews collected;
  const std::vector<ImageFilePair> pairs = find_image_pairs(dir, collected.rejected);
  if (pairs.empty()) {
    throw std::runtime_error(dir +
                             ": no leftNAME/rightNAME image pairs (.jpg, .png, .pgm) and no "
                             "mav0/ recording");
  }
  std::vector<cv::Point2f> l, r;
  for (const ImageFilePair& pair : pairs) {
    const std::string left_name = fs::path(pair.left).filename().string();
    const std::string right_name = fs::path(pair.right).filename().string();
    const std::string name = left_name + " + " + right_name;
    std::string error;
    const cv::Mat left = read_grey_picture(pair.left, error);
    if (left.empty()) {
      collected.rejected.push_back({name, left_name + ": " + error});
      continue;
    }
    const cv::Mat right = read_grey_picture(pair.right, error);
    if (right.empty()) {
      collected.rejected.push_back({name, right_name + ": " + error});
      continue;
    }
    if (collected.image_size.empty()) {
      collected.image_size = left.size();
    }
    if (left.size() != collected.image_size || right.size() != collected.image_size) {
      const bool left_off = left.size() != collected.image_size;
      collected.rejected.push_back({name, (left_off ? left_name : right_name) + " is " +
                                              size_text(left_off ? left.size() : right.size()) +
                                              ", the views are " +
                                              size_text(collected.image_size)});
      continue;
    }
    const bool left_found = find_chessboard_corners(left, detection, l);
    const bool right_found = find_chessboard_corners(right, detection, r);
    if (!left_found || !right_found) {
      collected.rejected.push_back({name, missing_board(left_found, right_found, left_name,
                                                        right_name, detection.inner_corners)});
      continue;
    }
    collected.views.push_back({name, l, r});
  }
  return collected;
}

CollectedViews collect_source_views(FrameSource& source, const ChessboardDetectionParams& detection,
                                    double every_s, int max_views, std::FILE* progress) {
  CollectedViews collected;
  collected.image_size = source.frame_size();
  StereoFrame frame;
  std::vector<cv::Point2f> l, r;
  const auto every_ns = static_cast<std::int64_t>(std::max(0.0, every_s) * 1e9);
  bool taken = false;
  std::int64_t last_ns = 0;
  while ((max_views <= 0 || std::cmp_less(collected.views.size(), max_views)) &&
         source.read(frame)) {
    if (taken && frame.t_ns - last_ns < every_ns) {
      continue;
    }
    const std::string name =
        "frame " + std::to_string(frame.index) + " (t " + std::to_string(frame.t_ns) + " ns)";
    if (frame.left.size() != collected.image_size || frame.right.size() != collected.image_size) {
      collected.rejected.push_back({name, "images of " + size_text(frame.left.size()) +
                                              ", the source's are " +
                                              size_text(collected.image_size)});
      continue;
    }
    if (!find_chessboard_corners(frame.left, detection, l) ||
        !find_chessboard_corners(frame.right, detection, r)) {
      ++collected.frames_without_board;
      continue;
    }
    collected.views.push_back({name, l, r});
    taken = true;
    last_ns = frame.t_ns;
    if (progress != nullptr) {
      std::fprintf(progress, "view %zu%s: %s\n", collected.views.size(),
                   max_views > 0 ? ("/" + std::to_string(max_views)).c_str() : "", name.c_str());
      std::fflush(progress);
    }
  }
  return collected;
}

StereoCalibrationRun calibrate_stereo_input(const Config& config,
                                            const StereoCalibrateRequest& request, std::FILE* out) {
  const StereoCalibratorParams params = calibrator_params(request);
  ChessboardDetectionParams detection;
  detection.inner_corners = request.board;
  StereoCalibrationRun run;
  std::string source_name = request.input;
  if (request.live) {
    // The cameras the config names, through its backend (V4L2 unless it says libcamera).
    Config live = config;
    if (live.source.type == SourceType::kReplay || is_depth_source(live.source.type)) {
      live.source.type = SourceType::kV4l2;  // a depth camera has no stereo pair to calibrate
    }
    Logger logger(LogLevel::kInfo);
    ConfiguredSource cameras = open_configured_source(live, logger);
    source_name = cameras.name;
    std::fprintf(out, "hold the board in view of both cameras; a view every %.1f s, %d views\n",
                 request.every_s, request.views);
    run.collected =
        collect_source_views(*cameras.source, detection, request.every_s, request.views, out);
  } else if (fs::is_directory(fs::path(request.input) / "mav0")) {
    ReplaySource replay(request.input, config.recording, ReplayOptions{false, false, 0});
    run.collected = collect_source_views(replay, detection, request.every_s, request.views, out);
  } else {
    run.collected = collect_folder_views(request.input, detection);
  }
  print_collected(out, run.collected, params, source_name);
  run.result = calibrate_stereo(run.collected.views, run.collected.image_size, params);
  print_result(out, run.result, params);
  return run;
}

int run_calibrate_stereo(const Config& config, const StereoCalibrateRequest& request) {
  // Before the views are taken (minutes in front of live cameras), not after.
  if (!request.write_path.empty()) {
    const fs::path parent = fs::absolute(request.write_path).parent_path();
    if (!fs::is_directory(parent) || ::access(parent.c_str(), W_OK) != 0) {
      std::fprintf(stderr, "stepguard calibrate stereo: --write %s: %s is no writable folder\n",
                   request.write_path.c_str(), parent.c_str());
      return 2;
    }
  }
  const StereoCalibrationRun run = calibrate_stereo_input(config, request, stdout);
  if (!request.write_path.empty()) {
    write_calibration_file(request.write_path, run.result.calibration);
    std::printf("wrote %s (use it as source.calibration_file, or replay --calibration)\n",
                request.write_path.c_str());
  }
  return 0;
}

MountCalibration measure_mount(const Config& config, const MountCalibrateRequest& request,
                               std::FILE* out) {
  apply_process_settings(config);
  SourceParams source = config.source;
  source.path = request.recording;
  if (!request.calibration.empty()) {
    source.calibration_file = request.calibration;
  }
  const StereoCalibration calibration = calibration_for(source);
  ReplaySource replay(
      request.recording, config.recording,
      ReplayOptions{false, false, static_cast<std::uint64_t>(std::max(0, request.max_frames))});
  if (replay.frame_size() != calibration.image_size) {
    throw std::runtime_error(request.recording + ": the images are " +
                             size_text(replay.frame_size()) + " but the calibration is for " +
                             size_text(calibration.image_size));
  }
  // The stages the service runs, for their rectification and matching alone: without a
  // tracked floor the guided matcher searches the whole range, so the floor is found
  // wherever the mount puts it.
  StereoStages stages(pipeline_params(config, calibration));
  MountCalibrator calibrator(config.ground_fit, stages.geometry(), config.mount,
                             MountCalibrationParams{});
  const int min_d16 = stages.matcher().range().min_disparity_px * 16;
  StereoFrame frame;
  DisparityFrame disparity;
  while (replay.read(frame)) {
    stages.match(frame, disparity);
    calibrator.add(disparity.disparity16, stages.matcher().valid_roi(), min_d16);
  }
  const MountCalibration m = calibrator.result();
  const auto refused = [&m](GroundFitRefusal r) {
    return m.refusals.at(static_cast<std::size_t>(r));
  };
  std::fprintf(out,
               "stepguard calibrate mount: %s at %dx%d: %d frames, %d floor fits (without: %d too "
               "few points, %d thin support, %d not a floor near the configured mount), %d "
               "outliers left out, %d in the mean\n",
               request.recording.c_str(), config.rectifier.width_px, config.rectifier.height_px,
               m.frames, m.fits, refused(GroundFitRefusal::kTooFewPoints),
               refused(GroundFitRefusal::kThinSupport), refused(GroundFitRefusal::kNotAFloor),
               m.outliers, m.kept);
  if (!m.measured(calibrator.params())) {
    throw std::runtime_error(request.recording + ": " + std::to_string(m.kept) +
                             " usable floor fits, the mount needs at least " +
                             std::to_string(calibrator.params().min_fits) +
                             " (stand still facing open flat floor)");
  }
  std::fprintf(out, "  camera height %.4f m  sd %.4f m   (configured %.3f m)\n",
               m.mean.camera_height_m, m.stddev.camera_height_m, config.mount.camera_height_m);
  std::fprintf(out, "  tilt          %.3f deg  sd %.3f deg   (configured %.2f deg)\n",
               m.mean.tilt_deg, m.stddev.tilt_deg, config.mount.tilt_deg);
  std::fprintf(out, "  roll          %.3f deg  sd %.3f deg   (configured %.2f deg)\n",
               m.mean.roll_deg, m.stddev.roll_deg, config.mount.roll_deg);
  std::fprintf(out, "  fits: mean inlier share %.3f, RMS residual %.2f cm\n", m.mean_inlier_share,
               m.mean_rms_residual_m * 100.0);
  if (!m.steady(calibrator.params())) {
    std::fprintf(out,
                 "  warning: the fits spread more than a rig held still gives (%.0f mm, %.1f "
                 "deg): was it moving? Record standing still facing open flat floor\n",
                 calibrator.params().steady_sd_height_m * 1000.0,
                 calibrator.params().steady_sd_angle_deg);
  }
  return m;
}

std::string mount_overlay_yaml(const MountCalibration& m, const std::string& recording) {
  char text[1024];
  std::snprintf(text, sizeof text,
                "# Mount measured by `stepguard calibrate mount` on %s:\n"
                "# %d of %d frames in the mean; sd %.4f m, %.3f deg tilt, %.3f deg roll.\n"
                "# Layer it over the site config: stepguard run -c stepguard.yaml -c THIS_FILE\n"
                "mount:\n"
                "  camera_height_m: %.4f\n  tilt_deg: %.3f\n  roll_deg: %.3f\n",
                recording.c_str(), m.kept, m.frames, m.stddev.camera_height_m, m.stddev.tilt_deg,
                m.stddev.roll_deg, m.mean.camera_height_m, m.mean.tilt_deg, m.mean.roll_deg);
  return text;
}

int run_calibrate_mount(const Config& config, const MountCalibrateRequest& request) {
  const MountCalibration m = measure_mount(config, request, stdout);
  if (request.write_path.empty()) {
    return 0;
  }
  write_file_atomically(request.write_path, mount_overlay_yaml(m, request.recording));
  // The overlay must load over the config it was measured with (a mount out of the
  // schema's ranges names itself here, file:line:column).
  load_config_file(request.write_path, config);
  std::printf("wrote %s (layer it: stepguard run -c site.yaml -c %s)\n", request.write_path.c_str(),
              request.write_path.c_str());
  return 0;
}

}  // namespace stepguard
