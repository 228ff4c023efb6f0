#include "drivers/replay_source.h"

#include <algorithm>
#include <fstream>

#include "drivers/calibration_io.h"
#include "drivers/image_files.h"
#include "drivers/recording_error.h"
#include "pipeline/runtime/clock.h"

namespace stepguard {

namespace {

std::vector<std::int64_t> timestamps(const EurocImageIndex& index) {
  std::vector<std::int64_t> t;
  t.reserve(index.rows.size());
  for (const EurocImageRow& row : index.rows) {
    t.push_back(row.t_ns);
  }
  return t;
}

}  // namespace

ReplaySource::ReplaySource(const std::string& recording_dir, const RecordingParams& params,
                           const ReplayOptions& options, WarningCallback warn)
    : params_(params),
      options_(options),
      warn_(std::move(warn)),
      left_(read_euroc_image_index(recording_dir + "/mav0/cam0")),
      right_(read_euroc_image_index(recording_dir + "/mav0/cam1")),
      imu_(read_euroc_imu(recording_dir + "/mav0")),
      clock_(options.realtime) {
  for (const std::vector<std::string>* problems :
       {&left_.problems, &right_.problems, &imu_.problems}) {
    if (!problems->empty() && params_.on_bad_frame == BadFramePolicy::kFail) {
      throw RecordingError(problems->front());
    }
    for (const std::string& problem : *problems) {
      this->warn(problem + " (row skipped)");
    }
    stats_.rejected_rows += problems->size();
  }
  const auto tolerance_ns = static_cast<std::int64_t>(params_.pair_tolerance_ms * 1e6);
  const StereoPairing pairing =
      pair_by_timestamp(timestamps(left_), timestamps(right_), tolerance_ns);
  pairs_ = pairing.pairs;
  stats_.pairs = pairs_.size();
  stats_.unpaired_left = pairing.unpaired_left.size();
  stats_.unpaired_right = pairing.unpaired_right.size();
  for (std::size_t l : pairing.unpaired_left) {
    this->warn(left_.csv_path + ":" + std::to_string(left_.rows[l].row) +
               ": left image has no right image within " +
               std::to_string(params_.pair_tolerance_ms) + " ms (unpaired)");
  }
  for (std::size_t r : pairing.unpaired_right) {
    this->warn(right_.csv_path + ":" + std::to_string(right_.rows[r].row) +
               ": right image has no left image within " +
               std::to_string(params_.pair_tolerance_ms) + " ms (unpaired)");
  }
  if (pairs_.empty()) {
    throw RecordingError(recording_dir + ": no stereo pairs (" + std::to_string(left_.rows.size()) +
                         " left and " + std::to_string(right_.rows.size()) + " right images)");
  }
  // The first pair fixes the size every later image must have.
  const EurocImageRow& first = left_.rows[pairs_.front().left];
  std::string error;
  const cv::Mat header = read_grey_image(first.path, GreyDepth::k8Bit, error);
  if (header.empty()) {
    throw RecordingError(first.path + " (" + left_.csv_path + " row " + std::to_string(first.row) +
                         ", frame 0): cannot read the image: " + error);
  }
  size_ = header.size();
  first_t_ns_ = first.t_ns;
  if (!imu_.samples.empty()) {
    if (const auto camera_from_imu = read_euroc_camera_from_imu(recording_dir + "/mav0")) {
      gyro_ = GyroIntegrator(*camera_from_imu);
      imu_axes_known_ = true;
    } else {
      this->warn(recording_dir +
                 "/mav0/imu0/sensor.yaml: missing; the IMU's axes are taken "
                 "to be the left camera's");
    }
  }
}

void ReplaySource::cancel() {
  clock_.cancel();
}

void ReplaySource::warn(const std::string& message) {
  if (warn_) {
    warn_(message);
  }
}

std::vector<std::int64_t> ReplaySource::pair_timestamps() const {
  std::vector<std::int64_t> t;
  for (const StereoPairing::Pair& p : pairs_) {
    t.push_back(left_.rows[p.left].t_ns);
  }
  return t;
}

bool ReplaySource::load(const EurocImageRow& row, cv::Mat& image, std::uint64_t frame) {
  const auto where = [&] {
    return row.path + " (" + row.path.substr(0, row.path.rfind("/data/")) + "/data.csv row " +
           std::to_string(row.row) + ", frame " + std::to_string(frame) + ")";
  };
  std::string problem;
  std::string error;
  // Read within the bytes an image of the recording's size can take, and decoded into the
  // frame's own buffer when it has the size (PNG decoding allocates inside libpng in any
  // case; a camera source fills its slots without this).
  if (!read_file_bytes(row.path, file_buffer_, error,
                       max_image_file_bytes(size_.width, size_.height))) {
    problem = error;
  } else if (!decode_grey_image(file_buffer_, GreyDepth::k8Bit, decoded_, error, size_)) {
    problem = "cannot decode the image: " + error;
  } else {
    decoded_.copyTo(image);
  }
  if (problem.empty()) {
    return true;
  }
  if (params_.on_bad_frame == BadFramePolicy::kFail) {
    throw RecordingError(where() + ": " + problem);
  }
  if (image.size() != size_ || image.type() != CV_8UC1) {
    image.create(size_, CV_8UC1);
  }
  warn(where() + ": " + problem + " (frame skipped)");
  return false;
}

bool ReplaySource::read(StereoFrame& frame) {
  if (options_.max_frames > 0 && stats_.delivered >= options_.max_frames) {
    return false;
  }
  for (;;) {
    if (next_ == pairs_.size()) {
      if (!options_.loop) {
        return false;
      }
      // Keep timestamps increasing across loops, one frame period after the last.
      if (!ReplayClock::next_loop_offset(first_t_ns_, left_.rows[pairs_.back().left].t_ns,
                                         pairs_.size(), loop_offset_ns_)) {
        warn(left_.csv_path + ": the next loop's timestamps would pass 2^63 ns; the replay ends");
        return false;
      }
      next_ = 0;
      next_imu_ = 0;
      gyro_.reset();
    }
    const std::uint64_t index = next_;
    const StereoPairing::Pair pair = pairs_[next_++];
    const EurocImageRow& left = left_.rows[pair.left];
    const EurocImageRow& right = right_.rows[pair.right];
    const std::int64_t t_ns = left.t_ns + loop_offset_ns_;
    if (!clock_.wait_due(t_ns, first_t_ns_)) {
      return false;
    }
    const std::int64_t read_start_ns = monotonic_ns();
    if (!load(left, frame.left, index) || !load(right, frame.right, index)) {
      ++stats_.skipped_frames;
      continue;
    }
    // The gyroscope up to this pair, skipped pairs' intervals included.
    const std::vector<ImuSample>& samples = imu_.samples;
    for (; next_imu_ < samples.size() && samples[next_imu_].t_ns <= left.t_ns; ++next_imu_) {
      ImuSample sample = samples[next_imu_];
      sample.t_ns += loop_offset_ns_;
      gyro_.add(sample);
    }
    frame.gyro = gyro_.take();
    frame.index = index;
    frame.t_ns = t_ns;
    // A camera stamps the exposure; a replay stamps the moment the pair is due.
    frame.t_mono_ns = clock_.capture_mono_ns(t_ns, first_t_ns_, read_start_ns);
    ++stats_.delivered;
    return true;
  }
}

}  // namespace stepguard
