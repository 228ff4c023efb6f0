#include "drivers/tum_rgbd_source.h"

#include <filesystem>

#include "drivers/image_files.h"
#include "drivers/recording_error.h"
#include "pipeline/runtime/clock.h"

namespace stepguard {

namespace {

TumIndex rgb_index(const std::string& dir) {
  if (!std::filesystem::exists(dir + "/rgb.txt")) {
    return TumIndex{dir + "/rgb.txt", {}, {}};  // depth alone: no grey view
  }
  return read_tum_index(dir, "rgb.txt");
}

}  // namespace

TumRgbdSource::TumRgbdSource(const std::string& sequence_dir, const DepthParams& depth,
                             const RecordingParams& params, const ReplayOptions& options,
                             WarningCallback warn)
    : depth_params_(depth),
      params_(params),
      options_(options),
      warn_(std::move(warn)),
      depth_(read_tum_index(sequence_dir, "depth.txt")),
      rgb_(rgb_index(sequence_dir)),
      clock_(options.realtime) {
  for (const std::vector<std::string>* problems : {&depth_.problems, &rgb_.problems}) {
    if (!problems->empty() && params_.on_bad_frame == BadFramePolicy::kFail) {
      throw RecordingError(problems->front());
    }
    for (const std::string& problem : *problems) {
      this->warn(problem + " (row skipped)");
    }
    stats_.rejected_rows += problems->size();
  }
  if (depth_.rows.empty()) {
    throw RecordingError(depth_.txt_path + ": no depth frames");
  }
  rgb_of_ = associate_nearest(depth_.rows, rgb_.rows,
                              static_cast<std::int64_t>(depth_params_.rgb_tolerance_ms * 1e6));
  stats_.pairs = depth_.rows.size();
  if (!rgb_.rows.empty()) {
    for (std::size_t i = 0; i < rgb_of_.size(); ++i) {
      if (rgb_of_[i] < 0) {
        ++stats_.unpaired_left;
        this->warn(depth_.txt_path + ":" + std::to_string(depth_.rows[i].line) +
                   ": depth frame has no rgb image within " +
                   std::to_string(depth_params_.rgb_tolerance_ms) + " ms (no grey view)");
      }
    }
  }
  // The first frame fixes the size every later image must have.
  const TumRow& first = depth_.rows.front();
  std::string error;
  const cv::Mat header = read_grey_image(first.path, GreyDepth::kAsStored, error);
  if (header.empty()) {
    throw RecordingError(first.path + " (" + depth_.txt_path + " line " +
                         std::to_string(first.line) +
                         ", frame 0): cannot read the depth map: " + error);
  }
  size_ = header.size();
}

void TumRgbdSource::warn(const std::string& message) {
  if (warn_) {
    warn_(message);
  }
}

bool TumRgbdSource::load(const TumRow& row, bool depth, cv::Mat& image, std::uint64_t frame) {
  const TumIndex& index = depth ? depth_ : rgb_;
  cv::Mat& decoded = depth ? decoded_depth_ : decoded_grey_;
  std::string problem;
  std::string error;
  if (!read_file_bytes(row.path, file_buffer_, error,
                       max_image_file_bytes(size_.width, size_.height))) {
    problem = error;
  } else if (!decode_grey_image(file_buffer_, depth ? GreyDepth::kAsStored : GreyDepth::k8Bit,
                                decoded, error, size_)) {
    problem = "cannot decode the image: " + error;
  } else if (depth && decoded.type() != CV_16UC1) {
    problem = "depth map is 8-bit, a TUM RGB-D depth map is 16-bit";
  } else if (decoded.size() != size_) {
    problem = "image is " + std::to_string(decoded.cols) + "x" + std::to_string(decoded.rows) +
              ", the sequence's first is " + std::to_string(size_.width) + "x" +
              std::to_string(size_.height);
  } else {
    decoded.copyTo(image);
    return true;
  }
  const std::string where = row.path + " (" + index.txt_path + " line " + std::to_string(row.line) +
                            ", frame " + std::to_string(frame) + ")";
  if (params_.on_bad_frame == BadFramePolicy::kFail) {
    throw RecordingError(where + ": " + problem);
  }
  warn(where + ": " + problem + " (frame skipped)");
  return false;
}

bool TumRgbdSource::read(StereoFrame& frame) {
  if (options_.max_frames > 0 && stats_.delivered >= options_.max_frames) {
    return false;
  }
  const std::int64_t first_t_ns = depth_.rows.front().t_ns;
  for (;;) {
    if (next_ == depth_.rows.size()) {
      if (!options_.loop) {
        return false;
      }
      if (!ReplayClock::next_loop_offset(first_t_ns, depth_.rows.back().t_ns, depth_.rows.size(),
                                         loop_offset_ns_)) {
        warn(depth_.txt_path + ": the next loop's timestamps would pass 2^63 ns; the replay ends");
        return false;
      }
      next_ = 0;
    }
    const std::size_t index = next_++;
    const TumRow& row = depth_.rows[index];
    const std::int64_t t_ns = row.t_ns + loop_offset_ns_;
    if (!clock_.wait_due(t_ns, first_t_ns)) {
      return false;
    }
    const std::int64_t read_start_ns = monotonic_ns();
    if (!load(row, true, frame.depth, index)) {
      ++stats_.skipped_frames;
      continue;
    }
    const int rgb = rgb_of_[index];
    if (rgb < 0 || !load(rgb_.rows[static_cast<std::size_t>(rgb)], false, frame.left, index)) {
      frame.left.release();  // no grey view for this frame
    }
    frame.right.release();
    frame.depth_units_per_m = depth_params_.units_per_m;
    frame.index = index;
    frame.t_ns = t_ns;
    frame.t_mono_ns = clock_.capture_mono_ns(t_ns, first_t_ns, read_start_ns);
    ++stats_.delivered;
    return true;
  }
}

}  // namespace stepguard
