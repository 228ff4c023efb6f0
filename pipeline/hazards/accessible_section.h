#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/mount.h"
#include "pipeline/geometry/rectified_geometry.h"
#include "pipeline/hazards/accessible_section_params.h"
#include "pipeline/hazards/free_path.h"

namespace stepguard {

// The directly accessible section (accessible-section-detection.txt, section 4): the
// floor the user can reach from where they stand. Each block's disparity gradient (eq. 1,
// fitted by least squares over the block's valid pixels rather than the 3x3 kernel of
// eq. 2) gives its orientation (eq. 3); a block is floor-like when its gradient points as
// the tracked floor's does within angle_tolerance_deg (the paper's pi/8 around upright,
// here around the floor's own direction, so a rolled rig keeps its floor), its magnitude
// is within gradient_ratio of the floor's (a wall facing the camera has almost none, a
// drop edge a jump) and it lies within height_tolerance_m of the floor. Blocks are
// grown from the image bottom (section 4.3) at the fine scale; a fine block too sparse
// to read takes its coarse block's verdict.
//
// Each block also gets a score: the smallest tolerance scale at which it would join the
// section (a minimax path from the bottom row), so that sweeping one threshold gives the
// paper's ROC and PR curves; score <= 1 is the section at the configured tolerances.
// Buffers are sized at construction: compute() allocates nothing.
class AccessibleSection {
 public:
  AccessibleSection(const AccessibleSectionParams& params, const RectifiedGeometry& geometry);

  FreePath compute(const cv::Mat& disparity16, const cv::Rect& roi, int min_valid_disparity16,
                   const Mount& floor);

  // Per fine block of the last compute(): its score (CV_32F, +inf where never reachable).
  const cv::Mat& block_scores() const { return score_; }
  int block_size_px() const { return fine_px_; }
  // The section as an image-sized mask (255 accessible) at a score threshold: for
  // evaluation, not the service.
  void mask(double threshold, cv::Mat& out) const;

 private:
  // Moments of a block's valid pixels in image coordinates, disparity in px.
  struct Sums {
    double n = 0, u = 0, v = 0, d = 0, uu = 0, uv = 0, vv = 0, ud = 0, vd = 0;
    void add(const Sums& o);
  };
  // The same gathered in integers, about the block's corner, disparity in 1/16 px: the
  // per-pixel work is five integer adds (the Cortex-A8's VFP has no pipelined doubles).
  struct BlockSums {
    std::int32_t n = 0, u = 0, v = 0, uu = 0, uv = 0, vv = 0;
    std::int64_t d = 0, ud = 0, vd = 0;
  };
  // One image row's part of a block: folded into its BlockSums at the row's end.
  struct RowSums {
    std::int32_t n = 0, u = 0, uu = 0;
    std::int64_t d = 0, ud = 0;
  };
  Sums absolute(int r, int c) const;
  // How far a block's fit lies from the floor, in units of the tolerances (inf: unread).
  float deviation(const Sums& s, int pixels, const Mount& floor) const;

  AccessibleSectionParams params_;
  RectifiedGeometry geometry_;
  int fine_px_ = 16;
  int cols_ = 0, rows_ = 0;      // fine blocks
  std::vector<BlockSums> sums_;  // per fine block
  std::vector<RowSums> row_;     // per block column, for the row being read
  cv::Mat score_;                // CV_32F rows_ x cols_
  cv::Mat deviation_;            // CV_32F rows_ x cols_
  // Min-heap entries: a block and the score it was pushed with (a later, better push
  // leaves a stale entry behind, skipped when popped).
  struct HeapEntry {
    float score;
    std::int32_t index;
  };
  std::vector<HeapEntry> heap_;
  std::vector<std::uint8_t> done_;
  double floor_a_ = 0.0, floor_b_ = 0.0, floor_c_ = 0.0;  // this frame's floor disparity plane
  double inv_floor_gradient_sq_ = 0.0;                    // 1 / |(a, b)|^2 of the floor's plane
  double inv_log_ratio_ = 0.0;                            // 1 / log(gradient_ratio)
};

}  // namespace stepguard
