#pragma once

#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/stereo_calibration.h"

namespace stepguard {

// A planar chessboard: its inner corners and the side of one square. The board's corner
// (i, j), in findChessboardCorners' order, lies at (i, j, 0) squares on the board.
struct ChessboardGeometry {
  cv::Size inner_corners{9, 6};
  double square_m = 0.025;  // metres, so the calibration's T is in metres

  // The corners on the board, row by row, z = 0.
  std::vector<cv::Point3f> object_points() const;
};

// The board's corners as both cameras saw them at one moment. `name` says where the view
// came from (the files, the frame) for messages.
struct StereoViewCorners {
  std::string name;
  std::vector<cv::Point2f> left;
  std::vector<cv::Point2f> right;
};

// How calibrate_stereo() models and solves the rig.
struct StereoCalibratorParams {
  ChessboardGeometry board;
  // calibrateCamera's flags for each camera alone. 0: k1, k2, p1, p2, k3, the model
  // OpenCV's calibration tutorial uses; cv::CALIB_RATIONAL_MODEL adds k4..k6.
  int camera_flags = 0;
  // false: stereoCalibrate with CALIB_FIX_INTRINSIC, R and T alone from the views (each
  // camera's intrinsics are as well fixed by its own views as they will be, and 13 views
  // do not fix 18+ parameters jointly any better). true: CALIB_USE_INTRINSIC_GUESS, every
  // parameter refined together, as OpenCV's stereo_calib sample does.
  bool refine_intrinsics = false;
  // A view whose stereo RMS exceeds this many times the median of all views (and
  // outlier_min_px) is rejected and the rig solved again without it. 0: keep every view.
  double outlier_factor = 0.0;
  double outlier_min_px = 0.5;
  int min_views = 3;  // fewer usable views: no calibration
  cv::TermCriteria criteria{cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6};
};

// One view's fit under the final calibration.
struct ViewCalibrationError {
  std::string name;
  double left_rms_px = 0.0;   // reprojection error of its corners in the left camera
  double right_rms_px = 0.0;  // and in the right one (stereoCalibrate's per-view errors)
  double row_mean_px = 0.0;   // |y_left - y_right| of its corners after rectification
  double row_max_px = 0.0;
  bool rejected = false;  // left out of the final solve (an outlier); errors from before
  std::string reason;     // why it was rejected
};

// What calibrate_stereo() found.
struct StereoCalibratorResult {
  StereoCalibration calibration;  // K1, D1, K2, D2, R, T (metres), image size
  double left_rms_px = 0.0;       // calibrateCamera's RMS of each camera alone
  double right_rms_px = 0.0;
  double stereo_rms_px = 0.0;  // stereoCalibrate's, over both cameras' corners
  double row_mean_px = 0.0;    // over every used corner, after rectification
  double row_max_px = 0.0;
  double baseline_m = 0.0;  // |T|
  // stereoRectify's output at the recorded size (CALIB_ZERO_DISPARITY, alpha 0, as
  // pipeline/stereo/stereo_rectifier.cpp rectifies).
  cv::Matx33d R1 = cv::Matx33d::eye(), R2 = cv::Matx33d::eye();
  cv::Matx34d P1, P2;
  std::vector<ViewCalibrationError> views;  // every view given, in order
  int used_views = 0;
};

// Calibrates a stereo rig from chessboard views (Zhang's method as OpenCV implements it):
// each camera's intrinsics by calibrateCamera on its own corners, then R and T by
// stereoCalibrate, then stereoRectify, and the epipolar check: every corner undistorted
// and rectified (undistortPoints with R1/P1, R2/P2) must land on the same row in both
// images. Pure: plain data in and out. Throws std::invalid_argument naming the view whose
// corners do not match the board, or when fewer than min_views views remain.
StereoCalibratorResult calibrate_stereo(std::span<const StereoViewCorners> views,
                                        cv::Size image_size, const StereoCalibratorParams& params);

}  // namespace stepguard
