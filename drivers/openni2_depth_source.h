#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "drivers/camera_event.h"
#include "drivers/camera_health.h"
#include "drivers/camera_params.h"
#include "drivers/depth_params.h"
#include "pipeline/runtime/frame_source.h"

namespace stepguard {

// A live depth camera through OpenNI2 (Kinect-class structured light, Xtion, Orbbec) as a
// FrameSource: depth.device (a URI; empty: the first device found) streams depth at
// depth.width_px x height_px and depth.fps, in millimetres or 100 um steps, unmirrored,
// each frame stamped with the device's clock anchored to CLOCK_MONOTONIC at the first frame
// after each open (t_mono_ns is the frame's arrival, so latency is measured from there).
// Where the device registers depth to its colour camera, the colour frame becomes the grey
// view; otherwise frames carry depth alone.
//
// The fault contract is the stereo cameras': a device missing at startup, failing, or
// silent for camera.frame_timeout_s is lost, told at once through the event callback and
// reopened with camera.reopen_max_s's backoff (drivers/camera_health.h); a device that
// offers no such mode is a DeviceError naming every mode it has. Built only where
// libopenni2-dev is installed (STEPGUARD_HAVE_OPENNI2); elsewhere the constructor says so.
class Openni2DepthSource : public FrameSource {
 public:
  using EventCallback = CameraHealth::EventCallback;

  Openni2DepthSource(const DepthParams& depth, const CameraParams& camera, EventCallback on_event);
  ~Openni2DepthSource() override;

  bool read(StereoFrame& frame) override;
  cv::Size frame_size() const override { return size_; }
  void cancel() override;

  const CaptureStats& stats() const { return stats_; }
  bool streaming() const { return streaming_.load(); }
  // The device's URI as OpenNI2 names it (the asked one until it has been opened).
  const std::string& device_name() const { return device_name_; }

 private:
  struct Device;  // OpenNI2's device and streams

  void open_device();
  void lose(const std::string& reason);
  bool wait_for_reopen();

  DepthParams depth_;
  CameraParams camera_;
  CaptureStats stats_;  // before health_, which counts into it
  CameraHealth health_;
  cv::Size size_;
  std::string device_name_;
  std::unique_ptr<Device> device_;
  std::int64_t last_frame_mono_ns_ = 0;
  std::int64_t last_t_ns_ = 0;
  std::uint64_t next_index_ = 0;
  std::atomic<bool> streaming_{false};
  std::atomic<bool> cancelled_{false};
  std::mutex wake_mutex_;
  std::condition_variable wake_;
};

}  // namespace stepguard
