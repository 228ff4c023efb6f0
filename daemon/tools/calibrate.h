#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "config/config.h"
#include "pipeline/calibration/chessboard_corners.h"
#include "pipeline/calibration/mount_calibration.h"
#include "pipeline/calibration/stereo_calibrator.h"
#include "pipeline/runtime/frame_source.h"

namespace stepguard {

// What `stepguard calibrate stereo` reads and writes.
struct StereoCalibrateRequest {
  std::string input;       // a folder of leftNAME/rightNAME images, or an EuRoC recording (mav0/)
  bool live = false;       // the config's cameras (camera section) instead of `input`
  cv::Size board{9, 6};    // inner corners
  double square_mm = 0.0;  // side of one square
  double every_s = 2.0;    // recordings and live cameras: one view at most this often
  int views = 20;          // recordings and live cameras: stop after this many (0: no limit)
  double outlier_factor = 0.0;  // StereoCalibratorParams::outlier_factor
  bool refine_intrinsics = false;
  bool rational = false;   // CALIB_RATIONAL_MODEL (k1..k6, p1, p2)
  std::string write_path;  // the calibration file to write; empty: print only
};

// What `stepguard calibrate mount` reads and writes.
struct MountCalibrateRequest {
  std::string recording;    // EuRoC recording made standing still on a flat floor
  std::string calibration;  // stereo calibration file (default: the config's, else sensor.yaml)
  int max_frames = 0;       // frames to fit (0: all)
  std::string write_path;   // the config overlay to write; empty: print only
};

// A view that was not used, and why, naming its files (or frame).
struct RejectedView {
  std::string name;
  std::string reason;
};

// The views an input gave: corners of those with the board in both images, the rejected
// ones, and the image size they share.
struct CollectedViews {
  std::vector<StereoViewCorners> views;
  std::vector<RejectedView> rejected;
  cv::Size image_size;
  int frames_without_board = 0;  // recordings and live: frames checked without it in both
};

// One left/right pair of image files in a folder.
struct ImageFilePair {
  std::string name;  // what follows "left"/"right" in both names, without the extension
  std::string left;
  std::string right;
};

// The pairs of a folder holding leftNAME.ext and rightNAME.ext (jpg, jpeg, png, pgm, ppm;
// the layout of OpenCV's stereo samples), matched by NAME, in NAME order. A file without
// its partner goes to `unmatched`, named.
std::vector<ImageFilePair> find_image_pairs(const std::string& dir,
                                            std::vector<RejectedView>& unmatched);

// Reads every pair of a folder and finds the board in both images; a pair that cannot be
// read, differs in size, or lacks the board in either image is rejected, named, with why.
CollectedViews collect_folder_views(const std::string& dir,
                                    const ChessboardDetectionParams& detection);

// Takes views from a frame source (a recording, live cameras): a pair at most every
// `every_s` seconds of its timestamps, when the board is found in both images, until
// `max_views` (0: the end of the source). Progress goes to `progress` when given.
CollectedViews collect_source_views(FrameSource& source, const ChessboardDetectionParams& detection,
                                    double every_s, int max_views, std::FILE* progress);

// Collects the views of the request, calibrates the rig and prints the figures to `out`:
// per view and overall reprojection RMS, rectified row error, baseline, focal lengths.
// Throws on inputs it cannot use, naming them.
struct StereoCalibrationRun {
  CollectedViews collected;
  StereoCalibratorResult result;
};
StereoCalibrationRun calibrate_stereo_input(const Config& config,
                                            const StereoCalibrateRequest& request, std::FILE* out);

// `stepguard calibrate stereo`: calibrate_stereo_input(), then the calibration file.
int run_calibrate_stereo(const Config& config, const StereoCalibrateRequest& request);

// Fits the floor of every frame of the recording (matched with the config's matcher) and
// averages the fits, printing the mean and spread to `out`.
MountCalibration measure_mount(const Config& config, const MountCalibrateRequest& request,
                               std::FILE* out);

// The config overlay that carries a measured mount (mount.camera_height_m, tilt_deg,
// roll_deg), to layer as `-c site.yaml -c mount.yaml`.
std::string mount_overlay_yaml(const MountCalibration& mount, const std::string& recording);

// `stepguard calibrate mount`: measure_mount(), then the overlay.
int run_calibrate_mount(const Config& config, const MountCalibrateRequest& request);

}  // namespace stepguard
