#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "drivers/camera_params.h"

namespace stepguard {

// What one V4L2 capture device is asked for.
struct V4l2Request {
  std::string device;  // /dev/videoN
  CameraPixelFormat pixel_format = CameraPixelFormat::kYuyv;
  cv::Size size;  // the whole frame
  double fps = 30.0;
  int buffers = 4;
};

// One frame the driver filled, lent until requeue(): its bytes stay valid while held.
struct V4l2Buffer {
  int index = -1;
  std::span<const std::uint8_t> data;
  std::int64_t t_ns = 0;       // the driver's capture timestamp, CLOCK_MONOTONIC
  std::uint32_t sequence = 0;  // the driver's frame counter (gaps are frames it dropped)
};

// One V4L2 capture device, streaming into a ring of mmap buffers allocated at open.
//
// The constructor opens the node, negotiates the format, size and frame rate, maps the
// buffers, queues them all and starts streaming; what the device refuses (a format it
// does not offer, another size) is a DeviceError naming the device, what was asked, what
// it gave and the formats it has. dequeue() never blocks: the caller poll()s fd(). A device
// that is gone or failing (ENODEV, EIO) throws a DeviceError with lost() set. Frames carry
// the driver's CLOCK_MONOTONIC timestamps; a driver without them is refused, since pairing
// and latency need them.
class V4l2Camera {
 public:
  explicit V4l2Camera(const V4l2Request& request);
  ~V4l2Camera();
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  int fd() const { return fd_; }
  const std::string& device() const { return request_.device; }
  std::size_t bytes_per_line() const { return bytes_per_line_; }
  double fps() const { return fps_; }  // as the driver set it (0 when it cannot tell)
  const std::string& driver() const { return driver_; }
  const std::string& card() const { return card_; }

  // The oldest filled buffer, or false when none is ready.
  bool dequeue(V4l2Buffer& buffer);
  // Gives a buffer back to the driver.
  void requeue(int index);

  // Frames the driver flagged as corrupt (V4L2_BUF_FLAG_ERROR), requeued unseen.
  std::uint64_t corrupt_frames() const { return corrupt_frames_; }

 private:
  struct Mapping {
    void* start = nullptr;
    std::size_t length = 0;
  };

  [[noreturn]] void fail(const std::string& what, int error) const;
  void negotiate();
  void map_buffers();

  V4l2Request request_;
  int fd_ = -1;
  std::string driver_;
  std::string card_;
  std::size_t bytes_per_line_ = 0;
  double fps_ = 0.0;
  std::vector<Mapping> mappings_;
  bool streaming_ = false;
  std::uint64_t corrupt_frames_ = 0;
};

// The V4L2 fourcc of a pixel format, and its name ("GREY", "YUYV", "MJPG").
std::uint32_t v4l2_fourcc_of(CameraPixelFormat format);
std::string fourcc_text(std::uint32_t fourcc);

}  // namespace stepguard
