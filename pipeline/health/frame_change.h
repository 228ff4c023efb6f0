#pragma once

#include <opencv2/core.hpp>

namespace stepguard {

// How much a camera's image changed since its previous one: the mean absolute difference of
// grey levels on a sparse grid (every step_px-th pixel of every step_px-th row: 4,800 pixels
// of a 640x480 view at step 8; scripts/instructions counts its cost, in its health column).
// The grid of the previous image is kept at construction's size: update() allocates
// nothing once the first image of a size has been seen.
class FrameChange {
 public:
  explicit FrameChange(int step_px = 8);

  // The change of `grey` (CV_8UC1) since the previous call, in grey levels; -1 for the
  // first image, an empty one, or one of another size (there is nothing to compare).
  double update(const cv::Mat& grey);

  // Forgets the previous image (the stream restarted).
  void reset() { have_previous_ = false; }

 private:
  int step_;
  cv::Mat previous_;  // the grid of the last image
  bool have_previous_ = false;
};

}  // namespace stepguard
