#include "drivers/v4l2_camera.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>

#include "drivers/device_error.h"

namespace stepguard {

namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int result = 0;
  do {
    result = ioctl(fd, request, arg);
  } while (result == -1 && errno == EINTR);
  return result;
}

// Errors of a device that is gone, or going: worth reopening later.
bool is_loss(int error) {
  return error == ENOENT || error == ENODEV || error == ENXIO || error == EIO || error == EBUSY ||
         error == EPIPE;
}

std::string size_text(std::uint32_t width, std::uint32_t height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// The formats a device offers, for the message that refuses another.
std::string offered_formats(int fd) {
  std::string list;
  v4l2_fmtdesc desc{};
  desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  for (desc.index = 0; xioctl(fd, VIDIOC_ENUM_FMT, &desc) == 0; ++desc.index) {
    list += (list.empty() ? "" : ", ") + fourcc_text(desc.pixelformat);
  }
  return list.empty() ? "none listed" : list;
}

}  // namespace

std::uint32_t v4l2_fourcc_of(CameraPixelFormat format) {
  switch (format) {
    case CameraPixelFormat::kGrey:
      return V4L2_PIX_FMT_GREY;
    case CameraPixelFormat::kYuyv:
      return V4L2_PIX_FMT_YUYV;
    case CameraPixelFormat::kMjpeg:
      return V4L2_PIX_FMT_MJPEG;
    case CameraPixelFormat::kBgr24:
      return V4L2_PIX_FMT_BGR24;
    case CameraPixelFormat::kRgb24:
      return V4L2_PIX_FMT_RGB24;
  }
  return 0;
}

std::string fourcc_text(std::uint32_t fourcc) {
  std::string text;
  for (int shift = 0; shift < 32; shift += 8) {
    const auto c = static_cast<char>((fourcc >> shift) & 0xffU);
    text += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  while (!text.empty() && text.back() == ' ') {
    text.pop_back();
  }
  return text;
}

V4l2Camera::V4l2Camera(const V4l2Request& request) : request_(request) {
  fd_ = ::open(request_.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    fail("cannot open", errno);
  }
  try {
    negotiate();
    map_buffers();
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_, VIDIOC_STREAMON, &type) != 0) {
      fail("cannot start streaming", errno);
    }
    streaming_ = true;
  } catch (...) {
    for (const Mapping& m : mappings_) {
      munmap(m.start, m.length);
    }
    ::close(fd_);
    throw;
  }
}

V4l2Camera::~V4l2Camera() {
  if (streaming_) {
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(fd_, VIDIOC_STREAMOFF, &type);  // fails harmlessly on a device already gone
  }
  for (const Mapping& m : mappings_) {
    munmap(m.start, m.length);
  }
  ::close(fd_);
}

void V4l2Camera::fail(const std::string& what, int error) const {
  throw DeviceError(request_.device + ": " + what + ": " + std::strerror(error), is_loss(error));
}

void V4l2Camera::negotiate() {
  v4l2_capability caps{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &caps) != 0) {
    fail("not a V4L2 device (VIDIOC_QUERYCAP)", errno);
  }
  driver_ = reinterpret_cast<const char*>(caps.driver);
  card_ = reinterpret_cast<const char*>(caps.card);
  const std::uint32_t device_caps =
      (caps.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? caps.device_caps : caps.capabilities;
  if ((device_caps & V4L2_CAP_VIDEO_CAPTURE) == 0 || (device_caps & V4L2_CAP_STREAMING) == 0) {
    throw DeviceError(
        request_.device + " (" + card_ + "): not a video capture device with streaming I/O", false);
  }

  const std::uint32_t asked_fourcc = v4l2_fourcc_of(request_.pixel_format);
  const auto asked_width = static_cast<std::uint32_t>(request_.size.width);
  const auto asked_height = static_cast<std::uint32_t>(request_.size.height);
  v4l2_format format{};
  format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  format.fmt.pix.width = asked_width;
  format.fmt.pix.height = asked_height;
  format.fmt.pix.pixelformat = asked_fourcc;
  format.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd_, VIDIOC_S_FMT, &format) != 0) {
    fail("cannot set the format " + fourcc_text(asked_fourcc) + " " +
             size_text(asked_width, asked_height),
         errno);
  }
  // Drivers adjust rather than refuse: what came back is what the frames will be.
  if (format.fmt.pix.pixelformat != asked_fourcc || format.fmt.pix.width != asked_width ||
      format.fmt.pix.height != asked_height) {
    throw DeviceError(request_.device + " (" + card_ + "): asked for " + fourcc_text(asked_fourcc) +
                          " " + size_text(asked_width, asked_height) + ", the driver gives " +
                          fourcc_text(format.fmt.pix.pixelformat) + " " +
                          size_text(format.fmt.pix.width, format.fmt.pix.height) + " (it offers " +
                          offered_formats(fd_) +
                          "; set camera.pixel_format, camera.width_px and camera.height_px)",
                      false);
  }
  if (format.fmt.pix.field != V4L2_FIELD_NONE && format.fmt.pix.field != V4L2_FIELD_ANY) {
    throw DeviceError(
        request_.device + " (" + card_ + "): gives interlaced fields; stereo needs whole frames",
        false);
  }
  bytes_per_line_ = format.fmt.pix.bytesperline;
  if (bytes_per_line_ == 0) {  // compressed formats have none
    bytes_per_line_ = asked_width;
  }

  // The frame rate: asked as a time per frame. A driver that cannot set it keeps its own.
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  parm.parm.capture.timeperframe.numerator = 1000;
  parm.parm.capture.timeperframe.denominator =
      static_cast<std::uint32_t>(std::lround(request_.fps * 1000.0));
  if (xioctl(fd_, VIDIOC_S_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator != 0) {
    fps_ = static_cast<double>(parm.parm.capture.timeperframe.denominator) /
           static_cast<double>(parm.parm.capture.timeperframe.numerator);
  }
}

void V4l2Camera::map_buffers() {
  v4l2_requestbuffers buffers{};
  buffers.count = static_cast<std::uint32_t>(request_.buffers);
  buffers.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buffers.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &buffers) != 0) {
    fail("cannot allocate mmap buffers", errno);
  }
  if (buffers.count < 2) {
    throw DeviceError(request_.device + ": the driver gave " + std::to_string(buffers.count) +
                          " buffer(s); streaming needs at least 2",
                      false);
  }
  mappings_.reserve(buffers.count);
  for (std::uint32_t i = 0; i < buffers.count; ++i) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    buffer.index = i;
    if (xioctl(fd_, VIDIOC_QUERYBUF, &buffer) != 0) {
      fail("cannot query buffer " + std::to_string(i), errno);
    }
    void* start = mmap(nullptr, buffer.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_,
                       static_cast<off_t>(buffer.m.offset));
    if (start == MAP_FAILED) {
      fail("cannot map buffer " + std::to_string(i), errno);
    }
    mappings_.push_back({start, buffer.length});
    if ((buffer.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) != V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
      throw DeviceError(
          request_.device + " (" + card_ + "): the driver's timestamps are not CLOCK_MONOTONIC",
          false);
    }
    if (xioctl(fd_, VIDIOC_QBUF, &buffer) != 0) {
      fail("cannot queue buffer " + std::to_string(i), errno);
    }
  }
}

bool V4l2Camera::dequeue(V4l2Buffer& out) {
  for (;;) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_DQBUF, &buffer) != 0) {
      if (errno == EAGAIN) {
        return false;
      }
      fail("capture failed", errno);
    }
    if ((buffer.flags & V4L2_BUF_FLAG_ERROR) != 0) {
      ++corrupt_frames_;
      requeue(static_cast<int>(buffer.index));
      continue;
    }
    const Mapping& m = mappings_.at(buffer.index);
    out.index = static_cast<int>(buffer.index);
    out.data = {static_cast<const std::uint8_t*>(m.start),
                std::min<std::size_t>(buffer.bytesused, m.length)};
    out.t_ns = static_cast<std::int64_t>(buffer.timestamp.tv_sec) * 1'000'000'000 +
               static_cast<std::int64_t>(buffer.timestamp.tv_usec) * 1000;
    out.sequence = buffer.sequence;
    return true;
  }
}

void V4l2Camera::requeue(int index) {
  v4l2_buffer buffer{};
  buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buffer.memory = V4L2_MEMORY_MMAP;
  buffer.index = static_cast<std::uint32_t>(index);
  if (xioctl(fd_, VIDIOC_QBUF, &buffer) != 0) {
    fail("cannot requeue buffer " + std::to_string(index), errno);
  }
}

}  // namespace stepguard
