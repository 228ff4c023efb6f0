#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/euroc_imu.h"
#include "drivers/euroc_index.h"
#include "drivers/recording_params.h"
#include "drivers/replay_clock.h"
#include "pipeline/ground/gyro_integrator.h"
#include "pipeline/runtime/frame_source.h"
#include "pipeline/runtime/stereo_pairing.h"

namespace stepguard {

// How a recording is played back.
struct ReplayOptions {
  bool realtime = true;          // deliver each pair at its recorded time; false: as fast as read
  bool loop = false;             // start again after the last pair
  std::uint64_t max_frames = 0;  // stop after this many pairs; 0 = no limit
};

// Counters of a replay, for the log and the tests.
struct ReplayStats {
  std::uint64_t pairs = 0;          // pairs in the recording
  std::uint64_t unpaired_left = 0;  // left images with no right image within tolerance
  std::uint64_t unpaired_right = 0;
  std::uint64_t rejected_rows = 0;   // index rows skipped (malformed, not increasing)
  std::uint64_t skipped_frames = 0;  // pairs skipped because an image could not be used
  std::uint64_t delivered = 0;
};

// Plays an EuRoC/ASL-layout stereo recording (mav0/cam0, mav0/cam1) as a FrameSource.
// Left and right images are paired by timestamp; a pair whose image is missing, unreadable
// or of the wrong size either stops the replay with a RecordingError naming the file, the
// data.csv row and the frame, or (BadFramePolicy::kSkip) is skipped, counted and reported
// through the warning callback. A recording with mav0/imu0 delivers each pair with the
// gyroscope's rotation since the previous one (StereoFrame::gyro), in the left camera's
// axes by the T_BS of imu0/sensor.yaml and cam0/sensor.yaml.
class ReplaySource : public FrameSource {
 public:
  using WarningCallback = std::function<void(std::string_view message)>;

  ReplaySource(const std::string& recording_dir, const RecordingParams& params,
               const ReplayOptions& options, WarningCallback warn = {});

  bool read(StereoFrame& frame) override;
  cv::Size frame_size() const override { return size_; }
  void cancel() override;

  const ReplayStats& stats() const { return stats_; }
  // The recording's IMU stream (mav0/imu0), when it has one: for the ground tracker.
  const EurocImu& imu() const { return imu_; }
  // How that IMU sits on the rig (w_camera = R w_imu): imu0/sensor.yaml's, else identity.
  const cv::Matx33d& camera_from_imu() const { return gyro_.camera_from_imu(); }
  // Whether the recording says how its IMU sits (an imu0/sensor.yaml).
  bool imu_axes_known() const { return imu_axes_known_; }
  // Sensor timestamps of the pairs, in delivery order.
  std::vector<std::int64_t> pair_timestamps() const;

 private:
  bool load(const EurocImageRow& row, cv::Mat& image, std::uint64_t frame);
  void warn(const std::string& message);

  RecordingParams params_;
  ReplayOptions options_;
  WarningCallback warn_;
  EurocImageIndex left_;
  EurocImageIndex right_;
  EurocImu imu_;
  GyroIntegrator gyro_;
  std::size_t next_imu_ = 0;  // the first IMU sample not yet integrated
  bool imu_axes_known_ = false;
  std::vector<StereoPairing::Pair> pairs_;
  cv::Size size_;
  std::vector<unsigned char> file_buffer_;
  cv::Mat decoded_;  // the last frame decoded, reused while frames keep their size
  std::size_t next_ = 0;
  std::int64_t first_t_ns_ = 0;
  std::int64_t loop_offset_ns_ = 0;
  ReplayClock clock_;
  ReplayStats stats_;
};

}  // namespace stepguard
