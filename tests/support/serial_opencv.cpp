// Linked into the ThreadSanitizer build's executables only: OpenCV's TBB worker pool is
// not instrumented, so TSan cannot see its synchronisation and reports races inside every
// cv::parallel_for_. Running OpenCV's loops in the calling thread, as on the one-core
// board, keeps every reported race one of the project's own threads.

#include <opencv2/core.hpp>

namespace {

const bool serial_opencv = [] {
  cv::setNumThreads(0);
  return true;
}();

}  // namespace
