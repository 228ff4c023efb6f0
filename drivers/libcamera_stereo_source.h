#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "drivers/camera_event.h"
#include "drivers/camera_health.h"
#include "drivers/camera_params.h"
#include "drivers/grey_converter.h"
#include "pipeline/runtime/frame_source.h"

namespace libcamera {
class Camera;
class CameraConfiguration;
class CameraManager;
class FrameBuffer;
class FrameBufferAllocator;
class Request;
class Stream;
}  // namespace libcamera

namespace stepguard {

// Live stereo pairs through libcamera, for boards whose sensors only it drives: two
// cameras paired by their buffers' timestamps (pair_live()), or one side-by-side camera.
// The same frame and fault contract as V4l2StereoSource: the newest pair, converted to
// grey; older completed requests are requeued unread; a camera that disconnects or sends
// nothing for frame_timeout_s is a loss reported at once through the callback, after which
// the camera manager is restarted and the cameras found again, with a backoff doubling
// from 0.1 s to reopen_max_s. A camera that refuses the format or size at startup is a
// DeviceError naming what it offers; one missing at startup is a loss.
//
// libcamera 0.0.3 aborts (an assertion in PipelineHandler::stop()) when a camera whose
// device vanished is stopped before libcamera has marked it disconnected: a loss is
// reported first, and the teardown waits up to a second for the disconnect.
//
// libcamera completes requests on its own thread; they are handed over through a small
// mutex-guarded list per camera, preallocated to the buffer count.
class LibcameraStereoSource : public FrameSource {
 public:
  using EventCallback = std::function<void(const CameraEvent& event)>;

  LibcameraStereoSource(const CameraParams& params, EventCallback on_event);
  ~LibcameraStereoSource() override;

  bool read(StereoFrame& frame) override;
  cv::Size frame_size() const override { return view_size_; }
  void cancel() override;

  const CaptureStats& stats() const { return stats_; }
  bool streaming() const { return streaming_; }

 private:
  struct View;

  void open_cameras();
  void open_view(View& view, const std::string& wanted, std::size_t index);
  void close_cameras();
  void lose(std::string device, const std::string& reason);
  bool wait_for_reopen();
  void on_request_completed(libcamera::Request* request);
  void on_disconnected();
  void requeue(View& view, libcamera::Request* request);
  void deliver(StereoFrame& frame, libcamera::Request* left, libcamera::Request* right);

  CameraParams params_;
  CaptureStats stats_;  // before health_, which counts into it
  CameraHealth health_;
  cv::Size view_size_;
  cv::Size device_size_;
  GreyConverter converter_;
  std::unique_ptr<libcamera::CameraManager> manager_;
  std::vector<std::unique_ptr<View>> views_;
  bool streaming_ = false;
  std::uint64_t next_index_ = 0;
  std::mutex mutex_;  // guards the views' completed lists and disconnected_
  std::condition_variable completed_;
  bool disconnected_ = false;
  std::atomic<bool> cancelled_{false};
};

}  // namespace stepguard
