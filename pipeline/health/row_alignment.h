#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace stepguard {

// One measurement of how far the right view's rows sit from the left's at a point: the
// content of left row v_px lies on right row v_px + dy_px. A perfectly rectified pair has
// dy 0 everywhere; a calibration that drifted does not.
struct RowOffsetSample {
  float u_px = 0.0F;  // where, in the left view
  float v_px = 0.0F;
  float dy_px = 0.0F;
};

// Where and how the rows are measured.
struct RowAlignmentParams {
  int grid_cols = 12;         // points across the view ...
  int grid_rows = 8;          // ... and down it
  int half_window_px = 5;     // the patch is (2 h + 1)^2 pixels
  int search_rows_px = 10;    // the coarse search's reach up and down
  int search_cols_px = 2;     // ... and along the row, about the disparity
  int iterations = 5;         // Gauss-Newton steps of the refinement, at most
  double min_gradient = 6.0;  // RMS vertical gradient a patch needs, grey levels a px
  // Real surfaces are fainter: the robustness matrix's photographs (terrazzo, stair carpet,
  // docs/robustness.md) give 3 to 6, and at 6 alone the check took 3 to 7 samples in 10 s
  // there and never corrected a 1 px offset. A view with fewer than faint_points textured
  // points at min_gradient is measured again at faint_min_gradient. Not always the lower
  // one: on a rich texture its weak patches pull a large rotation's fit off by 20 %.
  int faint_points = 24;  // a quarter of the grid
  double faint_min_gradient = 3.0;
  double max_residual = 10.0;  // RMS grey-level misfit above which a patch is refused
};

// Measures the rows' misalignment of a rectified pair on a grid of points, the online
// calibration check's first figure (issue 25). At each point of the left view with texture
// across its rows, the right view's patch is found by a coarse search about the disparity
// there (the matcher's, or the floor's where the matcher has none), then refined by
// Gauss-Newton on three parameters: the shift along the row, the shift across it (dy), and
// the shear of a plane's disparity changing row by row (Lucas and Kanade's registration
// with an affine column term; a floor seen in perspective shears a patch by its disparity
// gradient). Patch means are taken out, so a gain or exposure offset between the two
// sensors does not bias it.
//
// Buffers are sized at construction: measure() allocates nothing.
class RowAlignment {
 public:
  explicit RowAlignment(const RowAlignmentParams& params);

  // left and right: CV_8UC1, one size. disparity16: CV_16S in 1/16 px at that size (or
  // empty); where it holds less than min_d16, floor_disparity_px (a plane, d = a u + b v + c,
  // or nullptr) gives the starting disparity instead. Only points inside roi are measured.
  // expected_dy_px, when given (a plane dy = a u + b v + c: what the last fit predicts),
  // narrows the coarse search to a pixel about it, a quarter of the whole search's cost.
  // Returns the samples of this frame (valid until the next call).
  const std::vector<RowOffsetSample>& measure(const cv::Mat& left, const cv::Mat& right,
                                              const cv::Mat& disparity16, const cv::Rect& roi,
                                              int min_d16, const cv::Vec3d* floor_disparity_px,
                                              const cv::Vec3d* expected_dy_px = nullptr);

  const RowAlignmentParams& params() const { return params_; }
  // Points of the last measure() with texture across their rows: those a sample could have
  // come from. Many of them and few samples: the right view's rows are not where the search
  // looked (beyond its reach, or moved since the fit it was narrowed to).
  int textured_points() const { return textured_; }

 private:
  bool measure_point(const cv::Mat& left, const cv::Mat& right, int u0, int v0, double d0,
                     double min_gradient, const double* expected_dy, float* dy_px);

  RowAlignmentParams params_;
  int textured_ = 0;
  std::vector<RowOffsetSample> samples_;
  std::vector<float> template_, gx_, gy_;  // the left patch and its gradients
  std::vector<std::int16_t> template16_;   // the left patch, mean-free, for the search
  std::vector<float> right_;               // the right patch, resampled
};

}  // namespace stepguard
