#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/mount.h"
#include "pipeline/geometry/rectified_geometry.h"
#include "pipeline/hazards/obstacle_params.h"
#include "pipeline/hazards/obstacle_report.h"

namespace stepguard {

// Finds what stands on the floor ahead (robotic-sensing-partially-sighted.txt, section 3.1:
// ground-plane obstacle detection, a feature whose disparity is larger than the ground
// plane's; here every pixel of the dense disparity, measured as height above the tracked
// floor). Points from min_height_m to max_height_m above the floor and within max_range_m
// are binned on a polar grid over the floor (range in 5 cm rings, bearing in columns of
// field_deg), occupied cells are joined into clusters by 8-connectivity (the paper's
// Euclidean cluster extraction of navigation-assistance-rgbd.txt, section 5, on a grid
// instead of a kd-tree), and a cluster covering min_area_m2 of surface is an obstacle.
// Each sector reports its nearest.
//
// Heights, ranges and bearings are linear in the pixel's ray times its depth: a pixel costs
// a reciprocal for its depth and a few multiplies, and one that stands on the floor a
// division, a square root and a search of its column; the grid is sized at construction
// and detect() allocates nothing.
class ObstacleDetector {
 public:
  ObstacleDetector(const ObstacleParams& params, const RectifiedGeometry& geometry);

  // disparity16 is CV_16S in 1/16 px at the geometry's size; pixels below
  // min_valid_disparity16 carry no depth; only pixels inside roi are read. The floor is
  // the one `floor` sees (the ground tracker's estimate, or the configured mount).
  ObstacleReport detect(const cv::Mat& disparity16, const cv::Rect& roi, int min_valid_disparity16,
                        const Mount& floor);

  const ObstacleParams& params() const { return params_; }
  // Range ring width of the polar grid.
  static constexpr double kRingM = 0.05;
  static constexpr int kColumnsPerSector = 8;

 private:
  struct Cell {
    std::uint32_t points = 0;
    float range_sum_m = 0.0F;
    float tan_bearing_sum = 0.0F;
    float area_m2 = 0.0F;
    float max_height_m = 0.0F;
  };

  void cluster(ObstacleReport& report);

  ObstacleParams params_;
  RectifiedGeometry geometry_;
  int rings_ = 0;
  int columns_ = 0;
  std::vector<float> column_x_;  // (u - cx) / fx per image column
  std::vector<float>
      column_tan_edges_;     // tan of each bearing column's left edge, and the last right edge
  std::vector<Cell> cells_;  // rings_ x columns_, ring-major
  std::vector<std::int32_t> label_;    // per cell: cluster id, -1 none
  std::vector<std::int32_t> stack_;    // flood fill
  std::vector<double> cluster_area_;   // per cluster label
  std::vector<float> cluster_height_;  // per cluster label: its tallest point
};

}  // namespace stepguard
