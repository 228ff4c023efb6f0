#include "drivers/openni2_depth_source.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include "drivers/device_error.h"
#include "pipeline/runtime/clock.h"

#if STEPGUARD_HAVE_OPENNI2
#include <OpenNI.h>
#include <opencv2/imgproc.hpp>
#endif

namespace stepguard {

#if STEPGUARD_HAVE_OPENNI2

namespace {

std::string mode_name(const openni::VideoMode& mode) {
  return std::to_string(mode.getResolutionX()) + "x" + std::to_string(mode.getResolutionY()) +
         " at " + std::to_string(mode.getFps()) + " Hz";
}

bool is_depth_format(openni::PixelFormat format) {
  return format == openni::PIXEL_FORMAT_DEPTH_1_MM || format == openni::PIXEL_FORMAT_DEPTH_100_UM;
}

std::string openni_error() {
  return openni::OpenNI::getExtendedError();
}

// OpenNI2 is one context per process, started once and kept: its drivers' threads outlive
// any single source.
void initialise_openni() {
  static const openni::Status status = openni::OpenNI::initialize();
  if (status != openni::STATUS_OK) {
    throw DeviceError("OpenNI2 cannot start: " + openni_error(), false);
  }
}

}  // namespace

struct Openni2DepthSource::Device {
  openni::Device device;
  openni::VideoStream depth;
  openni::VideoStream colour;
  bool has_colour = false;
  double units_per_m = 1000.0;
  bool mirrored = false;  // the driver would not turn mirroring off
  int last_frame_index = -1;
  std::int64_t clock_offset_ns = 0;  // device clock to CLOCK_MONOTONIC, from the first frame
  bool clock_known = false;
  cv::Mat grey;  // the newest colour frame, in grey

  ~Device() {
    if (colour.isValid()) {
      colour.stop();
    }
    if (depth.isValid()) {
      depth.stop();
    }
    // Some OpenNI2 drivers (its DummyDevice, its file player) end their frame thread
    // without joining it; give it its last period before the stream goes.
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    colour.destroy();
    depth.destroy();
    device.close();
  }
};

Openni2DepthSource::Openni2DepthSource(const DepthParams& depth, const CameraParams& camera,
                                       EventCallback on_event)
    : depth_(depth),
      camera_(camera),
      health_(camera.reopen_max_s, std::move(on_event), stats_),
      size_(depth.width_px, depth.height_px),
      device_name_(depth.device.empty() ? "openni2" : depth.device) {
  initialise_openni();
  try {
    open_device();
  } catch (const DeviceError& e) {
    if (!e.lost()) {
      throw;  // there, but without the mode asked: reopening will not help
    }
    lose(e.what());
  }
}

Openni2DepthSource::~Openni2DepthSource() = default;

void Openni2DepthSource::open_device() {
  auto d = std::make_unique<Device>();
  const char* uri = depth_.device.empty() ? openni::ANY_DEVICE : depth_.device.c_str();
  if (d->device.open(uri) != openni::STATUS_OK) {
    throw DeviceError(device_name_ + ": cannot open: " + openni_error(), true);
  }
  device_name_ = d->device.getDeviceInfo().getUri();
  if (d->depth.create(d->device, openni::SENSOR_DEPTH) != openni::STATUS_OK) {
    throw DeviceError(device_name_ + ": no depth sensor: " + openni_error(), false);
  }
  const openni::VideoMode current = d->depth.getVideoMode();
  const bool as_asked =
      current.getResolutionX() == depth_.width_px && current.getResolutionY() == depth_.height_px &&
      current.getFps() == static_cast<int>(depth_.fps) && is_depth_format(current.getPixelFormat());
  if (!as_asked) {
    const openni::Array<openni::VideoMode>& modes =
        d->depth.getSensorInfo().getSupportedVideoModes();
    std::string offered;
    bool set = false;
    for (int i = 0; i < modes.getSize() && !set; ++i) {
      const openni::VideoMode& m = modes[i];
      if (!is_depth_format(m.getPixelFormat())) {
        continue;
      }
      offered += (offered.empty() ? "" : ", ") + mode_name(m);
      if (m.getResolutionX() == depth_.width_px && m.getResolutionY() == depth_.height_px &&
          m.getFps() == static_cast<int>(depth_.fps)) {
        set = d->depth.setVideoMode(m) == openni::STATUS_OK;
      }
    }
    if (!set) {
      throw DeviceError(device_name_ + ": asked for depth " + std::to_string(depth_.width_px) +
                            "x" + std::to_string(depth_.height_px) + " at " +
                            std::to_string(static_cast<int>(depth_.fps)) + " Hz, it gives " +
                            mode_name(current) + " (it offers " +
                            (offered.empty() ? "no other" : offered) +
                            "; set depth.width_px, depth.height_px and depth.fps)",
                        false);
    }
  }
  d->units_per_m = d->depth.getVideoMode().getPixelFormat() == openni::PIXEL_FORMAT_DEPTH_100_UM
                       ? 10000.0
                       : 1000.0;
  // The colour camera is the grey view only where the device maps depth onto it pixel
  // for pixel.
  if (d->device.hasSensor(openni::SENSOR_COLOR) &&
      d->device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR) &&
      d->colour.create(d->device, openni::SENSOR_COLOR) == openni::STATUS_OK) {
    openni::VideoMode mode = d->colour.getVideoMode();
    mode.setResolution(depth_.width_px, depth_.height_px);
    mode.setPixelFormat(openni::PIXEL_FORMAT_RGB888);
    d->has_colour = d->colour.setVideoMode(mode) == openni::STATUS_OK &&
                    d->device.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR) ==
                        openni::STATUS_OK &&
                    d->colour.start() == openni::STATUS_OK;
    if (!d->has_colour) {
      d->colour.destroy();
    }
  }
  // OpenNI2 mirrors its streams unless told not to (a mirrored frame puts an edge on the
  // user's left on the right motor). Where a driver keeps it on, frames are flipped back.
  d->mirrored =
      d->depth.setMirroringEnabled(false) != openni::STATUS_OK && d->depth.getMirroringEnabled();
  if (d->has_colour) {
    d->colour.setMirroringEnabled(false);
  }
  if (d->depth.start() != openni::STATUS_OK) {
    throw DeviceError(device_name_ + ": depth does not start: " + openni_error(), true);
  }
  d->grey.create(size_, CV_8UC1);
  d->grey.setTo(0);
  device_ = std::move(d);
  last_frame_mono_ns_ = monotonic_ns();
  streaming_.store(true);
  health_.back(device_name_);
}

bool Openni2DepthSource::read(StereoFrame& frame) {
  const std::int64_t timeout_ns = seconds_to_ns(camera_.frame_timeout_s);
  while (!cancelled_.load()) {
    if (!device_) {
      if (!wait_for_reopen()) {
        return false;
      }
      try {
        open_device();
      } catch (const DeviceError& e) {
        lose(e.what());
      }
      continue;
    }
    // In steps of 100 ms, so that cancel() is heard and silence is timed.
    openni::VideoStream* streams[] = {&device_->depth};
    int ready = -1;
    const openni::Status waited = openni::OpenNI::waitForAnyStream(streams, 1, &ready, 100);
    const std::int64_t now = monotonic_ns();
    if (waited == openni::STATUS_TIME_OUT) {
      if (now - last_frame_mono_ns_ > timeout_ns) {
        lose("no depth frame for " + std::to_string(camera_.frame_timeout_s) + " s");
      }
      continue;
    }
    openni::VideoFrameRef depth;
    if (waited != openni::STATUS_OK || device_->depth.readFrame(&depth) != openni::STATUS_OK ||
        !depth.isValid()) {
      lose("depth capture failed: " + openni_error());
      continue;
    }
    if (depth.getWidth() != size_.width || depth.getHeight() != size_.height) {
      ++stats_.corrupt;  // a frame of another mode (cropping): not this stream's
      if (now - last_frame_mono_ns_ > timeout_ns) {
        lose("no usable depth frame for " + std::to_string(camera_.frame_timeout_s) + " s");
      }
      continue;
    }
    if (device_->last_frame_index >= 0 && depth.getFrameIndex() > device_->last_frame_index + 1) {
      stats_.driver_dropped +=
          static_cast<std::uint64_t>(depth.getFrameIndex() - device_->last_frame_index - 1);
    }
    device_->last_frame_index = depth.getFrameIndex();
    last_frame_mono_ns_ = now;
    frame.depth.create(size_, CV_16UC1);
    const auto* rows = static_cast<const std::uint8_t*>(depth.getData());
    const cv::Mat in(size_, CV_16UC1, const_cast<std::uint8_t*>(rows),
                     static_cast<std::size_t>(depth.getStrideInBytes()));
    if (device_->mirrored) {
      cv::flip(in, frame.depth, 1);
    } else {
      in.copyTo(frame.depth);
    }
    frame.depth_units_per_m = device_->units_per_m;
    if (device_->has_colour) {
      openni::VideoStream* colour[] = {&device_->colour};
      openni::VideoFrameRef image;
      if (openni::OpenNI::waitForAnyStream(colour, 1, &ready, 0) == openni::STATUS_OK &&
          device_->colour.readFrame(&image) == openni::STATUS_OK && image.isValid() &&
          image.getWidth() == size_.width && image.getHeight() == size_.height) {
        const cv::Mat rgb(size_, CV_8UC3, const_cast<void*>(image.getData()),
                          static_cast<std::size_t>(image.getStrideInBytes()));
        cv::cvtColor(rgb, device_->grey, cv::COLOR_RGB2GRAY);
        if (device_->mirrored) {
          cv::flip(device_->grey, device_->grey, 1);
        }
      }
      frame.left.create(size_, CV_8UC1);
      device_->grey.copyTo(frame.left);
    } else {
      frame.left.release();
    }
    frame.right.release();
    // The device's clock (microseconds) keeps the frames' spacing free of arrival jitter,
    // but starts again with every stream: it is anchored to CLOCK_MONOTONIC at the first
    // frame after each open, so timestamps keep increasing across a reopen (the arbiter's
    // timers run on them).
    const auto device_ns = static_cast<std::int64_t>(depth.getTimestamp()) * 1000;
    if (!device_->clock_known) {
      device_->clock_offset_ns = now - device_ns;
      device_->clock_known = true;
    }
    const std::int64_t t_ns = device_ns + device_->clock_offset_ns;
    frame.index = next_index_++;
    frame.t_ns = std::max(t_ns, last_t_ns_ + 1);
    last_t_ns_ = frame.t_ns;
    frame.t_mono_ns = now;
    ++stats_.delivered;
    return true;
  }
  return false;
}

#else  // no OpenNI2

struct Openni2DepthSource::Device {};

Openni2DepthSource::Openni2DepthSource(const DepthParams& depth, const CameraParams& camera,
                                       EventCallback on_event)
    : depth_(depth),
      camera_(camera),
      health_(camera.reopen_max_s, std::move(on_event), stats_),
      size_(depth.width_px, depth.height_px) {
  throw DeviceError(
      "source.type openni2: this stepguard was built without OpenNI2 (install libopenni2-dev "
      "and build again)",
      false);
}

Openni2DepthSource::~Openni2DepthSource() = default;

void Openni2DepthSource::open_device() {}

bool Openni2DepthSource::read(StereoFrame&) {
  return false;
}

#endif

void Openni2DepthSource::lose(const std::string& reason) {
  // The person is told first; stopping the streams can follow.
  streaming_.store(false);
  health_.lost(device_name_, reason);
  device_.reset();
  health_.retry_later();
}

bool Openni2DepthSource::wait_for_reopen() {
  std::unique_lock lock(wake_mutex_);
  while (!cancelled_.load()) {
    const std::int64_t wait_ns = health_.next_attempt_mono_ns() - monotonic_ns();
    if (wait_ns <= 0) {
      return true;
    }
    wake_.wait_for(lock, std::chrono::nanoseconds(wait_ns));
  }
  return false;
}

void Openni2DepthSource::cancel() {
  {
    std::lock_guard lock(wake_mutex_);
    cancelled_.store(true);
  }
  wake_.notify_all();
}

}  // namespace stepguard
