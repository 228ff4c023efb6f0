#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "drivers/camera_event.h"
#include "drivers/camera_health.h"
#include "drivers/camera_params.h"
#include "drivers/grey_converter.h"
#include "drivers/v4l2_camera.h"
#include "pipeline/runtime/frame_source.h"

namespace stepguard {

// Live stereo pairs from V4L2 cameras as a FrameSource: two devices paired by their
// driver timestamps (pair_live()), or one side-by-side device split into its views.
//
// read() poll()s the devices and hands over the newest pair, converted to grey; older
// frames are requeued unread, so the pipeline always gets the latest instant. A camera that
// disappears (ENODEV, EIO) or sends nothing for frame_timeout_s is lost: both devices are
// closed, the event callback is told at once (the service turns it into a fault cue), and
// they are reopened with a backoff doubling from 0.1 s to reopen_max_s until they stream
// again, when the callback hears they are back and read() resumes. A device that exists
// but refuses the configuration at startup is a DeviceError from the constructor; a device
// missing at startup is a loss like any other (a daemon waits for its camera).
class V4l2StereoSource : public FrameSource {
 public:
  using EventCallback = std::function<void(const CameraEvent& event)>;

  V4l2StereoSource(const CameraParams& params, EventCallback on_event);
  ~V4l2StereoSource() override;

  bool read(StereoFrame& frame) override;
  cv::Size frame_size() const override { return view_size_; }
  void cancel() override;

  const CaptureStats& stats() const { return stats_; }
  bool streaming() const { return left_ != nullptr; }
  // The frame rate the driver of the left device set (0 until it streams).
  double fps() const { return fps_.load(); }

 private:
  struct Held {
    V4l2Buffer buffer;
    bool valid = false;
    std::uint32_t next_sequence = 0;
    bool sequence_known = false;
    std::int64_t last_frame_mono_ns = 0;  // when the held frame was dequeued
  };

  void open_cameras();
  // By value: the device name usually belongs to a camera this closes.
  void lose(std::string device, const std::string& reason);
  bool wait_for_reopen();
  void close_cameras();
  void take_newest(V4l2Camera& camera, Held& held);
  void release(V4l2Camera& camera, Held& held);
  void deliver(StereoFrame& frame);

  CameraParams params_;
  CaptureStats stats_;  // before health_, which counts into it
  CameraHealth health_;
  cv::Size view_size_;
  cv::Size device_size_;
  GreyConverter converter_;
  std::unique_ptr<V4l2Camera> left_;
  std::unique_ptr<V4l2Camera> right_;  // none in the side-by-side layout
  Held held_left_;
  Held held_right_;
  std::uint64_t next_index_ = 0;
  int wake_fd_ = -1;  // an eventfd cancel() writes to, so a blocked read() returns at once
  std::atomic<bool> cancelled_{false};
  std::atomic<double> fps_{0.0};
};

}  // namespace stepguard
