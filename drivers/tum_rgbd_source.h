#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/depth_params.h"
#include "drivers/recording_params.h"
#include "drivers/replay_clock.h"
#include "drivers/replay_source.h"
#include "drivers/tum_index.h"
#include "pipeline/runtime/frame_source.h"

namespace stepguard {

// Plays a depth camera's sequence in the TUM RGB-D layout (depth.txt and 16-bit PNG depth
// maps, depth.units_per_m readings per metre; rgb.txt and its images, when there, as the
// grey view) as a FrameSource: each frame carries the depth and, within
// depth.rgb_tolerance_ms, the nearest rgb image in grey, for the stages that look at the
// image. A frame whose depth map is missing, unreadable, not 16-bit or of another size
// stops the replay with a RecordingError naming the file, the depth.txt line and the frame,
// or (BadFramePolicy::kSkip) is skipped, counted and reported through the warning callback.
class TumRgbdSource : public FrameSource {
 public:
  using WarningCallback = std::function<void(std::string_view message)>;

  TumRgbdSource(const std::string& sequence_dir, const DepthParams& depth,
                const RecordingParams& params, const ReplayOptions& options,
                WarningCallback warn = {});

  bool read(StereoFrame& frame) override;
  cv::Size frame_size() const override { return size_; }
  void cancel() override { clock_.cancel(); }

  // pairs: depth frames; unpaired_left: depth frames without an rgb image in tolerance.
  const ReplayStats& stats() const { return stats_; }

 private:
  bool load(const TumRow& row, bool depth, cv::Mat& image, std::uint64_t frame);
  void warn(const std::string& message);

  DepthParams depth_params_;
  RecordingParams params_;
  ReplayOptions options_;
  WarningCallback warn_;
  TumIndex depth_;
  TumIndex rgb_;
  std::vector<int> rgb_of_;  // rgb_ row of each depth_ row, or -1
  cv::Size size_;
  std::vector<std::uint8_t> file_buffer_;
  cv::Mat decoded_depth_;  // one per kind, so that neither is reallocated frame by frame
  cv::Mat decoded_grey_;
  std::size_t next_ = 0;
  std::int64_t loop_offset_ns_ = 0;
  ReplayClock clock_;
  ReplayStats stats_;
};

}  // namespace stepguard
