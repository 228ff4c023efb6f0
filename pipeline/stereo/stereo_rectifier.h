#pragma once

#include <opencv2/core.hpp>

#include "pipeline/geometry/rectified_geometry.h"
#include "pipeline/geometry/stereo_calibration.h"
#include "pipeline/stereo/area_reducer.h"
#include "pipeline/stereo/rectifier_params.h"

namespace stepguard {

// Turns a raw stereo pair into a rectified pair at the working resolution: undistortion and
// rectification (OpenCV's stereoRectify model) at the recorded resolution, then reduction by
// pixel-area averaging, as the paper generated its lower resolutions (section 5.2). A pair
// that is already rectified (identical K, no distortion, R = I, T along x) skips the remap.
//
// All buffers are allocated on the first pair; later pairs of the same size allocate
// nothing. Not thread-safe: one instance per matching stage.
class StereoRectifier {
 public:
  StereoRectifier(const StereoCalibration& calibration, const RectifierParams& params);

  // Left and right are 8-bit greyscale at calibration.image_size. Outputs are written
  // in place at the working resolution.
  void rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out, cv::Mat& right_out);

  // One view alone, already registered (a depth camera's grey image): reduced to the
  // working resolution without remapping.
  void reduce_left(const cv::Mat& left, cv::Mat& left_out);

  // The rectified camera at the working resolution.
  const RectifiedGeometry& geometry() const { return geometry_; }

  // Whether the input needed undistortion/rectification (false for rectified recordings).
  bool remaps() const { return remap_; }

 private:
  cv::Size input_size_;
  RectifiedGeometry geometry_;
  bool remap_ = false;
  cv::Mat map_left_x_, map_left_y_, map_right_x_, map_right_y_;
  cv::Mat rectified_left_, rectified_right_;
  AreaReducer reducer_;
};

}  // namespace stepguard
