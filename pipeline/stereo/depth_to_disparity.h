#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/rectified_geometry.h"

namespace stepguard {

// A depth camera is expressed to the pipeline as this stereo rig: disparity is the
// currency of every stage after matching, so a depth frame becomes the disparity a pair
// this far apart would see. The seed rig's 12 cm keeps the matcher's range and the 1/16 px
// quantisation meaning what they mean for stereo (at 160x120 from a 525 px Kinect, 1/16 px
// is 1.6 cm of depth at 2 m).
constexpr double kDepthCameraBaselineM = 0.12;

// How a depth frame is reduced to the working resolution.
struct DepthConversionParams {
  // A working pixel needs this share of its sensor pixels to hold a reading; with fewer it
  // is invalid, as a block the matcher could not match.
  double min_valid_share = 0.5;
};

// Turns a depth camera's frame into the disparity the stereo matcher produces after
// matching, so that ground fitting, tracking and classification run unchanged on either
// (DESIGN.md: depth sensors feed the same stages). Each working pixel takes the sensor
// pixels whose centres fall inside it; their mean depth Z gives d = fx * T / Z
// (descending-stairs-low-power-stereo.txt, eq. 1) in 1/16 px, CV_16S, StereoBM's format.
// Sensor pixels without a reading (0) are left out; a working pixel with too few readings,
// or whose disparity falls below the search range, holds the matcher's invalid marker
// (min_disparity - 1) * 16.
//
// The depth image is registered to the rectified left view at its own resolution:
// `geometry` is that camera scaled to the working size (StereoRectifier's convention,
// pixel centres scaled). Tables are built here; convert() allocates nothing.
class DepthToDisparity {
 public:
  DepthToDisparity(cv::Size depth_size, const RectifiedGeometry& geometry, int min_disparity_px,
                   const DepthConversionParams& params = {});

  // depth: CV_16U of depth_size, units_per_m readings per metre (TUM RGB-D: 5000, OpenNI2
  // millimetres: 1000), 0 = no reading. disparity16 is (re)created at the working size.
  void convert(const cv::Mat& depth, double units_per_m, cv::Mat& disparity16);

  cv::Size depth_size() const { return depth_size_; }

 private:
  cv::Size depth_size_;
  cv::Size working_size_;
  double fx_baseline_ = 0.0;  // fx (working px) * T (m)
  std::int16_t invalid16_ = 0;
  std::int16_t min16_ = 0;
  double min_valid_share_ = 0.5;
  std::vector<int> row_of_;              // working row of each depth row
  std::vector<int> columns_in_;          // depth columns in each working column
  std::vector<int> column_first_;        // the first of them (their columns are contiguous)
  std::vector<int> rows_in_;             // depth rows in each working row
  std::vector<std::uint32_t> sum_;       // one working row: summed readings
  std::vector<std::uint32_t> readings_;  // one working row: how many readings
};

}  // namespace stepguard
