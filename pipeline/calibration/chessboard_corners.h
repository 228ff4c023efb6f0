#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace stepguard {

// How chessboard corners are found on one view: OpenCV's findChessboardCorners with
// adaptive thresholding and normalisation, retried on the image enlarged when it fails
// (small boards), as OpenCV's stereo_calib sample does (samples/cpp/stereo_calib.cpp),
// then cornerSubPix in a window sized to the board as the view shows it. The sample's
// fixed 11x11 half-window (23 px across) is wider than the nearest corners of a tilted
// board in its own images (21 px apart): it reaches the neighbouring squares' far edges
// and, at the rim, the board's border, and pulled corners up to 6.6 px (stereo RMS
// 0.45 px, rectified rows up to 3.6 px off). A half-window of 0.3 of the nearest
// corners' distance stays inside the corner's own four squares: 0.20 px and 0.61 px.
struct ChessboardDetectionParams {
  cv::Size inner_corners{9, 6};  // corners per row and per column, not squares
  int max_scale = 2;             // try the image enlarged up to this factor when not found
  double subpix_share = 0.3;     // half-window over the distance of the nearest two corners
  int min_subpix_half = 2;       // px, half-window bounds
  int max_subpix_half = 11;
  int subpix_iterations = 30;
  double subpix_epsilon = 0.01;
};

// The inner corners of a chessboard on an 8-bit grey image, in findChessboardCorners'
// order (row by row), refined to a fraction of a pixel. Returns false, with `corners`
// empty, when the whole board is not seen.
bool find_chessboard_corners(const cv::Mat& grey, const ChessboardDetectionParams& params,
                             std::vector<cv::Point2f>& corners);

}  // namespace stepguard
