#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/mount.h"
#include "pipeline/geometry/rectified_geometry.h"
#include "pipeline/hazards/staircase_model.h"
#include "pipeline/hazards/staircase_params.h"

namespace stepguard {

// What a cell of the staircase detector's grid shows, by its plane against the tracked floor
// (staircase-detection-modelling-rgbd.txt, section 4, plane classification): the floor; a
// step (of a staircase up or down); a vertical plane (a wall, or a riser: the paper's "walls");
// an obstacle (a plane neither horizontal nor vertical, or a horizontal level neither floor
// nor step: a table top, a box); kNone: too few points, too far, or too noisy to be a plane.
enum class SurfaceClass : std::uint8_t { kNone, kFloor, kStep, kWall, kObstacle };

// Staircases up and down (staircase-detection-modelling-rgbd.txt, sections 4-5) on the
// organised depth image, no kd-tree: the image is cut into cells of cell_px, each cell's
// points are taken into the tracked floor's frame and fitted with a plane (its normal),
// horizontal cells are grown into regions of one height (region growing over the grid's
// neighbours), a region whose heights scatter is not planar, and planar regions are
// classified against the floor: the floor itself, or step candidates from
// H_min - H_tol/2 above or below it. Candidates of one height that lie together form a
// level; levels chained from the floor make the staircase: taken by height, the lowest
// first, each a riser within the code's band above (or below) the one before, connected to
// it, and with the flight's even risers (section 5.1). The PCA of each level's footprint
// gives the width and the stairs' direction (section 5.2). Risers are the least-squares
// slope of level height over level number, treads the mean distance between consecutive
// step edges along that direction: near edges going up (a riser's foot is seen), far edges
// going down (a nosing is seen, the tread's back is hidden by the step above). A single
// step must be min_step_width_m wide, so a box top is not one; a flight min_flight_width_m.
// Buffers are sized at construction: detect() allocates nothing.
class StaircaseDetector {
 public:
  StaircaseDetector(const StaircaseParams& params, const RectifiedGeometry& geometry);

  StaircaseModel detect(const cv::Mat& disparity16, const cv::Rect& roi, int min_valid_disparity16,
                        const Mount& floor);

  // A footprint's extent on the floor: forward and lateral, from its cells' centres.
  struct Box {
    double f_lo = 1e9, f_hi = -1e9, l_lo = 1e9, l_hi = -1e9;
    void add(double f, double l);
    void add(const Box& other);
    // The distance between two footprints (0 where they overlap).
    double gap(const Box& other) const;
    // Whether two footprints lie at the same distance ahead: their forward extents overlap
    // by half the shorter one's.
    bool beside(const Box& other) const;
  };

  // Levels found in the last detect() (for tests and evaluation): height above the floor,
  // footprint centroid and extent. A level is the regions of one height that lie together
  // (section 4: a tread split by an occlusion is one step, a table at its height elsewhere
  // is not).
  struct Level {
    double height_m = 0.0;
    double area_m2 = 0.0;
    double forward_m = 0.0, lateral_m = 0.0;  // centroid
    double sum_w = 0.0;                       // cell weight (points)
    double ff = 0.0, fl = 0.0, ll = 0.0;      // weighted second moments of the footprint
    int col_min = 1 << 30, col_max = -1;      // grid columns its cells reach
    Box box;                                  // its cells' footprint
  };
  const std::vector<Level>& levels() const { return levels_; }
  // The class of each cell in the last detect(), row by row (cols() x rows() cells of
  // cell_px() pixels from the image's top left).
  const std::vector<SurfaceClass>& surfaces() const { return surface_; }
  int cols() const { return cols_; }
  int rows() const { return rows_; }
  int cell_px() const { return cell_px_; }

 private:
  struct Cell {
    double n = 0, f = 0, l = 0, h = 0, ff = 0, fl = 0, ll = 0, fh = 0, lh = 0, hh = 0;
    float area_m2 = 0.0F;
  };
  struct Region {
    double w = 0, f = 0, l = 0, h = 0, hh = 0, ff = 0, fl = 0, ll = 0;
    double area_m2 = 0.0;
    int col_min = 1 << 30, col_max = -1;  // grid columns its cells reach
    Box box;
  };

  // The levels a staircase model chained, from the first step.
  struct Chain {
    std::array<int, 16> levels{};
    int n = 0;
  };

  void fit_cells(const Mount& floor);
  void grow_regions();
  void form_levels();
  // The model of the levels chained from the floor upward (sign +1) or downward (-1);
  // `chain` gets its levels (none when it is no staircase).
  StaircaseModel model_chain(int sign, Chain& chain) const;
  // floor_beside_[k]: the height of the floor just before level k, for the levels that lie
  // about a riser from floor_h (NaN for the others, and where no floor is seen there).
  void floor_beside_levels(int sign, double floor_h, double lo, double hi) const;
  // Horizontal cells become step (a level either chain holds), floor (a level at the
  // tracked floor's height) or obstacle (any other level).
  void classify_levels(const Chain& up, const Chain& down);
  // The share-quantile of a level's cells projected on (a_f, a_l), of those whose
  // projection on (b_f, b_l) lies in [b_lo, b_hi].
  double quantile(int level, double a_f, double a_l, double share, double b_f = 0.0,
                  double b_l = 0.0, double b_lo = -1e9, double b_hi = 1e9) const;

  // The share-quantile, pixel by pixel (1 cm bins), of a level's points projected on
  // (a_f, a_l), of those whose projection on (b_f, b_l) lies in [b_lo, b_hi]: a step's edge
  // to well under a cell (a cell of a tread seen at a grazing angle is 10 cm long).
  double pixel_quantile(int level, double a_f, double a_l, double share, double b_f, double b_l,
                        double b_lo, double b_hi) const;
  // The same in each of `bands` (up to kMaxBands) equal bands of [b_lo, b_hi] into out[],
  // NaN for a band with fewer than min_pixels: where an occluder stands, a band's edge is
  // wrong, and the median over bands is not.
  void pixel_quantiles(int level, double a_f, double a_l, double share, double b_f, double b_l,
                       double b_lo, double b_hi, int bands, std::uint32_t min_pixels,
                       double* out) const;
  static constexpr int kMaxBands = 8;

  StaircaseParams params_;
  RectifiedGeometry geometry_;
  int cell_px_ = 4;
  int cols_ = 0, rows_ = 0;
  std::vector<float> column_x_;  // (u - cx) / fx
  std::vector<Cell> cells_;
  std::vector<std::uint8_t> horizontal_;
  std::vector<SurfaceClass> surface_;
  std::vector<double> cell_h_, cell_f_, cell_l_;  // per cell: mean height, forward, lateral
  std::vector<std::int32_t> label_;               // per cell: region, -1 none
  std::vector<std::int32_t> stack_;
  std::vector<Region> regions_;
  std::vector<std::int32_t> region_level_;  // per region: level, -1 none
  std::vector<Level> levels_;
  mutable std::vector<double> floor_beside_, floor_sum_, floor_weight_;  // per level
  mutable std::vector<std::int32_t> wanted_;
  mutable std::vector<float> projections_;        // quantile work
  mutable std::vector<std::uint32_t> histogram_;  // pixel_quantiles work, 1 cm bins per band
  mutable std::array<std::uint32_t, kMaxBands> band_total_{};
  // The frame being modelled, for pixel_quantile.
  const cv::Mat* disparity16_ = nullptr;
  cv::Rect area_;
  int min_d16_ = 1;
  cv::Vec3d down_, forward_, lateral_;
  double camera_height_m_ = 0.0;
};

}  // namespace stepguard
