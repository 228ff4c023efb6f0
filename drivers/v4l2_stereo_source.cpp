#include "drivers/v4l2_stereo_source.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <ctime>
#include <utility>

#include "drivers/device_error.h"
#include "pipeline/runtime/clock.h"
#include "pipeline/runtime/live_pairing.h"

namespace stepguard {

V4l2StereoSource::V4l2StereoSource(const CameraParams& params, EventCallback on_event)
    : params_(params),
      health_(params.reopen_max_s, std::move(on_event), stats_),
      view_size_(params.width_px, params.height_px),
      device_size_(
          params.layout == CameraLayout::kSideBySide ? 2 * params.width_px : params.width_px,
          params.height_px),
      converter_(params.pixel_format, device_size_) {
  wake_fd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (wake_fd_ < 0) {
    throw DeviceError("cannot create the capture wake-up eventfd", false);
  }
  try {
    open_cameras();
  } catch (const DeviceError& e) {
    if (!e.lost()) {
      ::close(wake_fd_);
      throw;  // there, but refusing the configuration: reopening will not help
    }
    lose(params_.left_device, e.what());
  }
}

V4l2StereoSource::~V4l2StereoSource() {
  close_cameras();
  ::close(wake_fd_);
}

void V4l2StereoSource::open_cameras() {
  const CameraPixelFormat format = params_.pixel_format;
  left_ = std::make_unique<V4l2Camera>(
      V4l2Request{params_.left_device, format, device_size_, params_.fps, params_.buffers});
  if (params_.layout == CameraLayout::kTwoDevices) {
    try {
      right_ = std::make_unique<V4l2Camera>(
          V4l2Request{params_.right_device, format, device_size_, params_.fps, params_.buffers});
    } catch (...) {
      left_.reset();
      throw;
    }
  }
  fps_.store(left_->fps());
  const std::int64_t now = monotonic_ns();
  held_left_ = Held{};
  held_right_ = Held{};
  held_left_.last_frame_mono_ns = now;
  held_right_.last_frame_mono_ns = now;
  health_.back(params_.left_device);
}

void V4l2StereoSource::close_cameras() {
  // Buffers still held go with their device: unmapping returns them.
  held_left_.valid = false;
  held_right_.valid = false;
  right_.reset();
  left_.reset();
}

void V4l2StereoSource::lose(std::string device, const std::string& reason) {
  close_cameras();
  health_.lost(std::move(device), reason);
  health_.retry_later();
}

bool V4l2StereoSource::wait_for_reopen() {
  while (!cancelled_.load()) {
    const std::int64_t wait_ns = health_.next_attempt_mono_ns() - monotonic_ns();
    if (wait_ns <= 0) {
      return true;
    }
    pollfd wake{wake_fd_, POLLIN, 0};
    poll(&wake, 1, static_cast<int>(wait_ns / 1'000'000 + 1));
  }
  return false;
}

void V4l2StereoSource::take_newest(V4l2Camera& camera, Held& held) {
  V4l2Buffer buffer;
  while (camera.dequeue(buffer)) {
    if (held.valid) {
      camera.requeue(held.buffer.index);  // never read: a newer instant came
      ++stats_.superseded;
    }
    if (held.sequence_known && buffer.sequence > held.next_sequence) {
      stats_.driver_dropped += buffer.sequence - held.next_sequence;
    }
    held.sequence_known = true;
    held.next_sequence = buffer.sequence + 1;
    held.buffer = buffer;
    held.valid = true;
    held.last_frame_mono_ns = monotonic_ns();
  }
}

void V4l2StereoSource::release(V4l2Camera& camera, Held& held) {
  if (held.valid) {
    held.valid = false;
    camera.requeue(held.buffer.index);
  }
}

void V4l2StereoSource::deliver(StereoFrame& frame) {
  const bool side_by_side = right_ == nullptr;
  try {
    converter_.convert(held_left_.buffer.data, left_->bytes_per_line(), frame.left,
                       side_by_side ? &frame.right : nullptr);
    if (!side_by_side) {
      converter_.convert(held_right_.buffer.data, right_->bytes_per_line(), frame.right);
    }
  } catch (const DeviceError&) {
    ++stats_.corrupt;  // an undecodable frame: the next one will do
    release(*left_, held_left_);
    if (right_) {
      release(*right_, held_right_);
    }
    throw;
  }
  const std::int64_t dequeued_ns =
      side_by_side ? held_left_.last_frame_mono_ns
                   : std::min(held_left_.last_frame_mono_ns, held_right_.last_frame_mono_ns);
  frame.index = next_index_++;
  frame.t_ns = held_left_.buffer.t_ns;
  frame.t_mono_ns = held_left_.buffer.t_ns;  // the driver's CLOCK_MONOTONIC capture time
  release(*left_, held_left_);
  if (right_) {
    release(*right_, held_right_);
  }
  const std::int64_t now = monotonic_ns();
  stats_.last_latency_ns.store(now - frame.t_ns);
  stats_.last_hold_ns.store(now - dequeued_ns);
  ++stats_.delivered;
}

bool V4l2StereoSource::read(StereoFrame& frame) {
  frame.left.create(view_size_, CV_8UC1);
  frame.right.create(view_size_, CV_8UC1);
  const std::int64_t timeout_ns = seconds_to_ns(params_.frame_timeout_s);
  while (!cancelled_.load()) {
    if (!left_) {
      if (!wait_for_reopen()) {
        return false;
      }
      try {
        open_cameras();
      } catch (const DeviceError& e) {
        lose(params_.left_device, e.what());
      }
      continue;
    }
    const std::int64_t now = monotonic_ns();
    const std::int64_t oldest =
        right_ ? std::min(held_left_.last_frame_mono_ns, held_right_.last_frame_mono_ns)
               : held_left_.last_frame_mono_ns;
    const std::int64_t until_timeout_ms = (oldest + timeout_ns - now) / 1'000'000 + 1;
    pollfd fds[3] = {{left_->fd(), POLLIN, 0}, {wake_fd_, POLLIN, 0}, {-1, POLLIN, 0}};
    if (right_) {
      fds[2].fd = right_->fd();
    }
    if (poll(fds, right_ ? 3 : 2,
             static_cast<int>(std::clamp<std::int64_t>(until_timeout_ms, 0, 100))) < 0 &&
        errno != EINTR) {
      lose(params_.left_device, "poll failed");
      continue;
    }
    if (cancelled_.load()) {
      return false;
    }
    // Each device is read by its own call, so a failure names the device that failed.
    V4l2Camera* failing = left_.get();
    try {
      if (fds[0].revents != 0) {
        take_newest(*left_, held_left_);
      }
      failing = right_.get();
      if (right_ && fds[2].revents != 0) {
        take_newest(*right_, held_right_);
      }
    } catch (const DeviceError& e) {
      lose(failing->device(), e.what());
      continue;
    }
    const std::int64_t after = monotonic_ns();
    for (const auto& [camera, held] :
         {std::pair{left_.get(), &held_left_}, std::pair{right_.get(), &held_right_}}) {
      if (camera != nullptr && after - held->last_frame_mono_ns > timeout_ns) {
        char reason[64];
        std::snprintf(reason, sizeof reason, "no frame for %.2f s",
                      static_cast<double>(after - held->last_frame_mono_ns) * 1e-9);
        lose(camera->device(), reason);
        break;
      }
    }
    if (!left_ || !held_left_.valid) {
      continue;
    }
    try {
      if (!right_) {
        deliver(frame);
        return true;
      }
      if (!held_right_.valid) {
        continue;
      }
      switch (pair_live(held_left_.buffer.t_ns, held_right_.buffer.t_ns,
                        seconds_to_ns(params_.pair_tolerance_ms * 1e-3))) {
        case LivePairing::kPair:
          deliver(frame);
          return true;
        case LivePairing::kDropLeft:
          release(*left_, held_left_);
          ++stats_.unpaired;
          break;
        case LivePairing::kDropRight:
          release(*right_, held_right_);
          ++stats_.unpaired;
          break;
      }
    } catch (const DeviceError& e) {
      if (e.lost()) {
        lose(params_.left_device, e.what());
      }
      // otherwise a corrupt frame, counted by deliver(): wait for the next
    }
  }
  return false;
}

void V4l2StereoSource::cancel() {
  cancelled_.store(true);
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t written = ::write(wake_fd_, &one, sizeof one);
}

}  // namespace stepguard
