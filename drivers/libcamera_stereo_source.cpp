#include "drivers/libcamera_stereo_source.h"

#include <sys/mman.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <sstream>
#include <utility>

#include <libcamera/libcamera.h>

#include "drivers/device_error.h"
#include "pipeline/runtime/clock.h"
#include "pipeline/runtime/live_pairing.h"

namespace stepguard {

namespace {

libcamera::PixelFormat libcamera_format_of(CameraPixelFormat format) {
  switch (format) {
    case CameraPixelFormat::kGrey:
      return libcamera::formats::R8;
    case CameraPixelFormat::kYuyv:
      return libcamera::formats::YUYV;
    case CameraPixelFormat::kMjpeg:
      return libcamera::formats::MJPEG;
    case CameraPixelFormat::kBgr24:
      return libcamera::formats::RGB888;  // DRM naming: B, G, R in memory
    case CameraPixelFormat::kRgb24:
      return libcamera::formats::BGR888;
  }
  return {};
}

}  // namespace

// One camera, configured and streaming: its buffers mapped once, its requests reused.
struct LibcameraStereoSource::View {
  struct Mapping {
    void* base = nullptr;
    std::size_t length = 0;
    std::size_t offset = 0;
  };

  std::string id;
  std::shared_ptr<libcamera::Camera> camera;
  std::unique_ptr<libcamera::CameraConfiguration> config;
  std::unique_ptr<libcamera::FrameBufferAllocator> allocator;
  libcamera::Stream* stream = nullptr;
  std::size_t stride = 0;
  std::vector<std::unique_ptr<libcamera::Request>> requests;
  std::map<const libcamera::FrameBuffer*, Mapping> mappings;
  std::vector<libcamera::Request*> done;  // completed, oldest first; guarded by mutex_
  libcamera::Request* held = nullptr;     // the newest completed, taken from done
  std::int64_t last_frame_mono_ns = 0;
  bool acquired = false;
  bool started = false;
};

LibcameraStereoSource::LibcameraStereoSource(const CameraParams& params, EventCallback on_event)
    : params_(params),
      health_(params.reopen_max_s, std::move(on_event), stats_),
      view_size_(params.width_px, params.height_px),
      device_size_(
          params.layout == CameraLayout::kSideBySide ? 2 * params.width_px : params.width_px,
          params.height_px),
      converter_(params.pixel_format, device_size_) {
  try {
    open_cameras();
  } catch (const DeviceError& e) {
    if (!e.lost()) {
      close_cameras();
      throw;
    }
    lose(params_.left_device, e.what());
  }
}

LibcameraStereoSource::~LibcameraStereoSource() {
  close_cameras();
}

void LibcameraStereoSource::open_view(View& view, const std::string& wanted, std::size_t index) {
  // A camera id as `cam --list` prints it, or its place in that list.
  const std::vector<std::shared_ptr<libcamera::Camera>> cameras = manager_->cameras();
  std::string known;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    known += (known.empty() ? "" : ", ") + std::to_string(i) + ": " + cameras[i]->id();
    if (cameras[i]->id() == wanted || std::to_string(i) == wanted) {
      view.camera = cameras[i];
    }
  }
  if (!view.camera) {
    throw DeviceError(
        "libcamera: no camera '" + wanted + "' (cameras: " + (known.empty() ? "none" : known) + ")",
        true);
  }
  view.id = view.camera->id();
  if (view.camera->acquire() != 0) {
    throw DeviceError("libcamera: camera " + view.id + " is in use by another program", true);
  }
  view.acquired = true;
  view.config = view.camera->generateConfiguration({libcamera::StreamRole::Viewfinder});
  if (!view.config || view.config->size() != 1) {
    throw DeviceError("libcamera: camera " + view.id + " cannot make a viewfinder stream", false);
  }
  libcamera::StreamConfiguration& stream = view.config->at(0);
  const libcamera::PixelFormat asked = libcamera_format_of(params_.pixel_format);
  const libcamera::Size size(static_cast<unsigned>(device_size_.width),
                             static_cast<unsigned>(device_size_.height));
  stream.pixelFormat = asked;
  stream.size = size;
  stream.bufferCount = static_cast<unsigned>(params_.buffers);
  const libcamera::CameraConfiguration::Status status = view.config->validate();
  if (status == libcamera::CameraConfiguration::Invalid || stream.pixelFormat != asked ||
      stream.size != size) {
    std::string offered;
    for (const libcamera::PixelFormat& f : stream.formats().pixelformats()) {
      offered += (offered.empty() ? "" : ", ") + f.toString();
    }
    throw DeviceError("libcamera: camera " + view.id + ": asked for " + asked.toString() + " " +
                          size.toString() + ", it gives " + stream.pixelFormat.toString() + " " +
                          stream.size.toString() + " (it offers " + offered +
                          "; set camera.pixel_format, camera.width_px and camera.height_px)",
                      false);
  }
  if (view.camera->configure(view.config.get()) != 0) {
    throw DeviceError("libcamera: camera " + view.id + " refused its configuration", false);
  }
  view.stream = stream.stream();
  view.stride = stream.stride;
  view.allocator = std::make_unique<libcamera::FrameBufferAllocator>(view.camera);
  if (view.allocator->allocate(view.stream) < 0) {
    throw DeviceError("libcamera: camera " + view.id + ": cannot allocate buffers", true);
  }
  for (const std::unique_ptr<libcamera::FrameBuffer>& buffer :
       view.allocator->buffers(view.stream)) {
    // Packed formats have one plane; map its dmabuf once for the life of the stream.
    const libcamera::FrameBuffer::Plane& plane = buffer->planes().front();
    const std::size_t length = plane.offset + plane.length;
    void* base = mmap(nullptr, length, PROT_READ, MAP_SHARED, plane.fd.get(), 0);
    if (base == MAP_FAILED) {
      throw DeviceError("libcamera: camera " + view.id + ": cannot map a buffer", true);
    }
    view.mappings[buffer.get()] = View::Mapping{base, length, plane.offset};
    std::unique_ptr<libcamera::Request> request = view.camera->createRequest(index);
    if (!request || request->addBuffer(view.stream, buffer.get()) != 0) {
      throw DeviceError("libcamera: camera " + view.id + ": cannot make a request", true);
    }
    view.requests.push_back(std::move(request));
  }
  view.done.reserve(view.requests.size());
  view.camera->requestCompleted.connect(this, &LibcameraStereoSource::on_request_completed);
  view.camera->disconnected.connect(this, &LibcameraStereoSource::on_disconnected);
  libcamera::ControlList controls;
  const auto frame_us = static_cast<std::int64_t>(1e6 / params_.fps);
  controls.set(libcamera::controls::FrameDurationLimits,
               libcamera::Span<const std::int64_t, 2>({frame_us, frame_us}));
  if (view.camera->start(&controls) != 0) {
    throw DeviceError("libcamera: camera " + view.id + " cannot start", true);
  }
  view.started = true;
  for (const std::unique_ptr<libcamera::Request>& request : view.requests) {
    view.camera->queueRequest(request.get());
  }
  view.last_frame_mono_ns = monotonic_ns();
}

void LibcameraStereoSource::open_cameras() {
  manager_ = std::make_unique<libcamera::CameraManager>();
  if (manager_->start() != 0) {
    manager_.reset();
    throw DeviceError("libcamera: the camera manager cannot start", true);
  }
  {
    std::lock_guard lock(mutex_);
    disconnected_ = false;
  }
  const bool two = params_.layout == CameraLayout::kTwoDevices;
  views_.push_back(std::make_unique<View>());
  open_view(*views_.back(), params_.left_device, 0);
  if (two) {
    views_.push_back(std::make_unique<View>());
    open_view(*views_.back(), params_.right_device, 1);
  }
  streaming_ = true;
  health_.back(views_.front()->id);
}

void LibcameraStereoSource::close_cameras() {
  streaming_ = false;
  for (std::unique_ptr<View>& view : views_) {
    if (view->started) {
      view->camera->stop();  // completes what is queued, as cancelled
    }
    if (view->camera) {
      view->camera->requestCompleted.disconnect(this);
      view->camera->disconnected.disconnect(this);
    }
    view->requests.clear();
    for (const auto& [buffer, mapping] : view->mappings) {
      munmap(mapping.base, mapping.length);
    }
    view->mappings.clear();
    if (view->allocator && view->stream != nullptr) {
      view->allocator->free(view->stream);
    }
    view->allocator.reset();
    if (view->acquired) {
      view->camera->release();
    }
    view->config.reset();
    view->camera.reset();
  }
  views_.clear();
  if (manager_) {
    manager_->stop();
    manager_.reset();
  }
}

void LibcameraStereoSource::lose(std::string device, const std::string& reason) {
  // The person is told first; tearing down can wait.
  health_.lost(std::move(device), reason);
  if (streaming_) {
    // libcamera 0.0.3 aborts the process (an assertion in PipelineHandler::stop()) when a
    // camera whose device has vanished is stopped before libcamera has marked it
    // disconnected; once it has, stop() returns -ENODEV at once. A vanished device's
    // removal reaches libcamera through udev within milliseconds, so wait for it a little;
    // a camera that is only silent is there, and stops cleanly after the wait.
    std::unique_lock lock(mutex_);
    completed_.wait_for(lock, std::chrono::seconds(1),
                        [this] { return disconnected_ || cancelled_.load(); });
  }
  close_cameras();
  health_.retry_later();
}

bool LibcameraStereoSource::wait_for_reopen() {
  std::unique_lock lock(mutex_);
  while (!cancelled_.load()) {
    const std::int64_t wait_ns = health_.next_attempt_mono_ns() - monotonic_ns();
    if (wait_ns <= 0) {
      return true;
    }
    completed_.wait_for(lock,
                        std::chrono::nanoseconds(std::min<std::int64_t>(wait_ns, 100'000'000)));
  }
  return false;
}

void LibcameraStereoSource::on_request_completed(libcamera::Request* request) {
  if (request->status() == libcamera::Request::RequestCancelled) {
    return;  // stopping
  }
  std::lock_guard lock(mutex_);
  const std::size_t view = static_cast<std::size_t>(request->cookie());
  if (view < views_.size()) {
    views_[view]->done.push_back(request);  // within its reserved capacity: no allocation
  }
  completed_.notify_one();
}

void LibcameraStereoSource::on_disconnected() {
  std::lock_guard lock(mutex_);
  disconnected_ = true;
  completed_.notify_one();
}

void LibcameraStereoSource::requeue(View& view, libcamera::Request* request) {
  request->reuse(libcamera::Request::ReuseBuffers);
  view.camera->queueRequest(request);
}

void LibcameraStereoSource::deliver(StereoFrame& frame, libcamera::Request* left,
                                    libcamera::Request* right) {
  const auto data_of = [](View& view, libcamera::Request* request) {
    libcamera::FrameBuffer* buffer = request->buffers().begin()->second;
    const View::Mapping& m = view.mappings.at(buffer);
    const std::size_t used = buffer->metadata().planes()[0].bytesused;
    return std::span<const std::uint8_t>(static_cast<const std::uint8_t*>(m.base) + m.offset,
                                         std::min(used, m.length - m.offset));
  };
  View& lv = *views_[0];
  converter_.convert(data_of(lv, left), lv.stride, frame.left,
                     right == nullptr ? &frame.right : nullptr);
  if (right != nullptr) {
    converter_.convert(data_of(*views_[1], right), views_[1]->stride, frame.right);
  }
  const auto t_ns =
      static_cast<std::int64_t>(left->buffers().begin()->second->metadata().timestamp);
  frame.index = next_index_++;
  frame.t_ns = t_ns;
  frame.t_mono_ns = t_ns;  // the driver's capture time, CLOCK_MONOTONIC
  stats_.last_latency_ns.store(monotonic_ns() - t_ns);
  ++stats_.delivered;
}

bool LibcameraStereoSource::read(StereoFrame& frame) {
  frame.left.create(view_size_, CV_8UC1);
  frame.right.create(view_size_, CV_8UC1);
  const auto timeout_ns = static_cast<std::int64_t>(params_.frame_timeout_s * 1e9);
  const auto tolerance_ns = static_cast<std::int64_t>(params_.pair_tolerance_ms * 1e6);
  while (!cancelled_.load()) {
    if (!streaming_) {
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
    bool disconnected = false;
    {
      std::unique_lock lock(mutex_);
      completed_.wait_for(lock, std::chrono::milliseconds(100), [this] {
        return disconnected_ || cancelled_.load() ||
               std::all_of(views_.begin(), views_.end(), [](const std::unique_ptr<View>& v) {
                 return !v->done.empty() || v->held != nullptr;
               });
      });
      disconnected = disconnected_;
      const std::int64_t now = monotonic_ns();
      for (std::unique_ptr<View>& view : views_) {
        for (libcamera::Request* request : view->done) {
          if (view->held != nullptr) {
            requeue(*view, view->held);  // never read: a newer instant came
            ++stats_.superseded;
          }
          view->held = request;
          view->last_frame_mono_ns = now;
        }
        view->done.clear();
      }
    }
    if (cancelled_.load()) {
      return false;
    }
    if (disconnected) {
      lose(views_.front()->id, "camera disconnected");
      continue;
    }
    const std::int64_t now = monotonic_ns();
    bool timed_out = false;
    for (const std::unique_ptr<View>& view : views_) {
      if (now - view->last_frame_mono_ns > timeout_ns) {
        char reason[64];
        std::snprintf(reason, sizeof reason, "no frame for %.2f s",
                      static_cast<double>(now - view->last_frame_mono_ns) * 1e-9);
        lose(view->id, reason);
        timed_out = true;
        break;
      }
    }
    if (timed_out || views_.front()->held == nullptr) {
      continue;
    }
    View& left = *views_.front();
    if (views_.size() == 1) {
      try {
        deliver(frame, left.held, nullptr);
      } catch (const DeviceError&) {
        ++stats_.corrupt;
        requeue(left, std::exchange(left.held, nullptr));
        continue;
      }
      requeue(left, std::exchange(left.held, nullptr));
      return true;
    }
    View& right = *views_[1];
    if (right.held == nullptr) {
      continue;
    }
    const auto t_of = [](libcamera::Request* r) {
      return static_cast<std::int64_t>(r->buffers().begin()->second->metadata().timestamp);
    };
    switch (pair_live(t_of(left.held), t_of(right.held), tolerance_ns)) {
      case LivePairing::kPair: {
        bool ok = true;
        try {
          deliver(frame, left.held, right.held);
        } catch (const DeviceError&) {
          ++stats_.corrupt;
          ok = false;
        }
        requeue(left, std::exchange(left.held, nullptr));
        requeue(right, std::exchange(right.held, nullptr));
        if (ok) {
          return true;
        }
        break;
      }
      case LivePairing::kDropLeft:
        requeue(left, std::exchange(left.held, nullptr));
        ++stats_.unpaired;
        break;
      case LivePairing::kDropRight:
        requeue(right, std::exchange(right.held, nullptr));
        ++stats_.unpaired;
        break;
    }
  }
  return false;
}

void LibcameraStereoSource::cancel() {
  cancelled_.store(true);
  std::lock_guard lock(mutex_);
  completed_.notify_all();
}

}  // namespace stepguard
