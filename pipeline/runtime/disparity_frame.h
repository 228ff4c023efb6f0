#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "pipeline/ground/gyro_interval.h"
#include "pipeline/hazards/stair_edge_cue.h"
#include "pipeline/health/calibration_health.h"

namespace stepguard {

// The matching stage's output for one pair: disparity at the working resolution, in 1/16
// px (CV_16S, StereoBM's format), and how long rectification and matching took. A depth
// camera's frame arrives here converted to the same disparity (DepthToDisparity).
struct DisparityFrame {
  std::uint64_t index = 0;
  std::int64_t t_ns = 0;
  std::int64_t t_mono_ns = 0;
  std::int64_t match_ns = 0;    // rectify + resize + match
  std::int64_t rectify_ns = 0;  // rectify + resize alone
  double searched_share = 1.0;  // share of the whole disparity range the matcher searched
  cv::Mat disparity16;
  cv::Rect valid_roi;            // where disparity could be measured (the matcher's window margin)
  GyroInterval gyro;             // the frame's, passed on to ground tracking
  double mean_grey = -1.0;       // of the rectified left view, 0..255; -1 for a depth camera
  StairEdgeResult image_stairs;  // stair edges in the left view, where its depth was sparse
  // The smaller of the two views' change since the previous pair (pipeline/health/
  // frame_change.h), grey levels; -1 when there was nothing to compare with.
  double frame_change_grey = -1.0;
  CalibrationHealth calibration;  // the online calibration check, as of its last look
};

}  // namespace stepguard
