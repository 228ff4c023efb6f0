#pragma once

#include <opencv2/core.hpp>

#include "pipeline/runtime/stereo_frame.h"

namespace stepguard {

// Where stereo pairs come from: a recording now, cameras later. read() fills a
// preallocated frame (reusing its images), blocks until the pair is due, and returns false
// at the end of the stream; a fault it cannot skip is thrown as an exception that names
// what failed.
class FrameSource {
 public:
  virtual ~FrameSource() = default;

  virtual bool read(StereoFrame& frame) = 0;

  // Size of the images read() delivers.
  virtual cv::Size frame_size() const = 0;

  // Makes a read() blocked in another thread, and every later one, return false soon.
  // Called from the thread that stops the pipeline.
  virtual void cancel() {}
};

}  // namespace stepguard
