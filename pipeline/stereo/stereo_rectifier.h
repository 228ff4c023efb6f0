#pragma once

#include <opencv2/core.hpp>

#include "pipeline/geometry/rectified_geometry.h"
#include "pipeline/geometry/row_offset_model.h"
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

  // Moves the right view's rows by `correction` (the online calibration check's measured
  // misalignment, pipeline/health/calibration_monitor.h): the corrected right view at
  // (u, v) is the rectified one at (u, v + dy(u, v)), dy in the recorded resolution's
  // pixels about the rectified principal point. The right view's map is rebuilt from the
  // calibration's, so corrections do not accumulate; a zero correction restores it. A
  // rectified recording is remapped on its right view from the first non-zero correction.
  // Allocates on the first call only (the maps of the recorded size).
  void set_row_correction(const RowOffsetModel& correction);
  const RowOffsetModel& row_correction() const { return correction_; }
  // The rectified principal point at the recorded resolution.
  cv::Point2d camera_principal_point() const { return camera_principal_; }

 private:
  cv::Size input_size_;
  RectifiedGeometry geometry_;
  bool remap_ = false;        // both views are undistorted and rectified
  bool remap_right_ = false;  // the right view is remapped (remap_, or a row correction)
  cv::Point2d camera_principal_;
  RowOffsetModel correction_;
  cv::Mat map_left_x_, map_left_y_, map_right_x_, map_right_y_;
  cv::Mat base_right_x_, base_right_y_;  // CV_32FC1: the calibration's own right map
  cv::Mat corrected_x_, corrected_y_;    // CV_32FC1: where the correction samples it
  cv::Mat sampled_x_, sampled_y_;        // CV_32FC1: the calibration's map, resampled
  cv::Mat rectified_left_, rectified_right_;
  AreaReducer reducer_;
};

}  // namespace stepguard
