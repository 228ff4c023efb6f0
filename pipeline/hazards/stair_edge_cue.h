#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace stepguard {

// Parameters of the image cue for stairs (robotic-sensing-partially-sighted.txt, section
// 5.1): the paper's k = 20 lines, delta = 20 degrees and l_min = 25 %.
struct StairEdgeParams {
  int best_lines = 20;             // k: the longest Hough segments considered
  double group_deg = 20.0;         // delta: lines of one group lie within this of each other
  double min_length_share = 0.25;  // l_min, as a share of the image width
  int min_lines = 3;               // a group needs this many distinct edges
  double max_residual_px = 3.0;    // RMS distance of the lines from their vanishing point
  double max_spacing_ratio = 3.0;  // regular spacing: largest over smallest gap between edges
};

// What the image cue found.
struct StairEdgeResult {
  bool possible = false;     // a group of long, near-parallel, concurrent, regularly spaced lines
  int lines = 0;             // edges in the group
  double centre_u_px = 0.0;  // mean column of the group's midpoints
};

// Stair edges in a grey image where the depth is too sparse to model steps: Canny edges,
// probabilistic Hough segments, the longest k not near vertical, grouped by angle; a group
// must meet at one vanishing point (least squares, eq. of section 5.1.1; nearly parallel
// lines meet at infinity, which passes), outside the image, with its edges regularly
// spaced down the image. Canny and Hough allocate their work areas: the cue runs only on
// frames the matcher could not read.
class StairEdgeCue {
 public:
  explicit StairEdgeCue(const StairEdgeParams& params);

  StairEdgeResult detect(const cv::Mat& grey);

 private:
  StairEdgeParams params_;
  cv::Mat edges_;
  std::vector<cv::Vec4i> segments_;
};

}  // namespace stepguard
