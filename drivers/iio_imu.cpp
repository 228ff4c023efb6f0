#include "drivers/iio_imu.h"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "drivers/device_error.h"
#include "pipeline/runtime/clock.h"

namespace stepguard {

namespace fs = std::filesystem;

namespace {

std::optional<std::string> read_text(const std::string& path) {
  std::ifstream file(path);
  if (!file) {
    return std::nullopt;
  }
  std::ostringstream text;
  text << file.rdbuf();
  std::string s = text.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) {
    s.pop_back();
  }
  return s;
}

bool write_text(const std::string& path, const std::string& value) {
  std::ofstream file(path);
  file << value << '\n';
  file.flush();
  return static_cast<bool>(file);
}

std::optional<double> read_number(const std::string& path) {
  const std::optional<std::string> text = read_text(path);
  if (!text || text->empty()) {
    return std::nullopt;
  }
  char* end = nullptr;
  const double value = std::strtod(text->c_str(), &end);
  if (end == text->c_str() || *end != '\0') {
    return std::nullopt;
  }
  return value;
}

}  // namespace

IioImu::IioImu(const ImuParams& params, const IioRoots& roots) : params_(params) {
  find_device(params_.device, roots);
  const char axes[] = {'x', 'y', 'z'};
  for (std::size_t i = 0; i < 3; ++i) {
    accel_[i] = axis("accel", axes[i]);
    gyro_[i] = axis("anglvel", axes[i]);
  }
  if (fs::exists(dir_ + "/scan_elements") && fs::exists(dir_ + "/buffer/enable") &&
      fs::exists(roots.dev + "/" + device_number_)) {
    start_buffer(roots);
    return;
  }
  if (fs::exists(dir_ + "/sampling_frequency")) {
    write_text(dir_ + "/sampling_frequency", std::to_string(params_.rate_hz));
  }
  for (Axis* a : {&accel_[0], &accel_[1], &accel_[2], &gyro_[0], &gyro_[1], &gyro_[2]}) {
    a->raw_fd = ::open(a->raw_path.c_str(), O_RDONLY | O_CLOEXEC);
    if (a->raw_fd < 0) {
      throw DeviceError(a->raw_path + ": cannot open: " + std::strerror(errno), true);
    }
  }
}

IioImu::~IioImu() {
  if (fd_ >= 0) {
    ::close(fd_);
    write_text(dir_ + "/buffer/enable", "0");
  }
  for (Axis* a : {&accel_[0], &accel_[1], &accel_[2], &gyro_[0], &gyro_[1], &gyro_[2]}) {
    if (a->raw_fd >= 0) {
      ::close(a->raw_fd);
    }
  }
}

void IioImu::find_device(const std::string& wanted, const IioRoots& roots) {
  if (wanted.empty()) {
    throw DeviceError("imu.device: name the IIO device (its name, iio:deviceN or a path)", false);
  }
  if (wanted.front() == '/') {
    dir_ = wanted;
  } else if (wanted.rfind("iio:device", 0) == 0) {
    dir_ = roots.sysfs + "/" + wanted;
  } else {
    std::string seen;
    std::error_code error;
    for (const fs::directory_entry& entry : fs::directory_iterator(roots.sysfs, error)) {
      const std::optional<std::string> name = read_text(entry.path().string() + "/name");
      if (name && *name == wanted) {
        dir_ = entry.path().string();
        break;
      }
      if (name) {
        seen += (seen.empty() ? "" : ", ") + *name;
      }
    }
    if (dir_.empty()) {
      throw DeviceError("no IIO device named '" + wanted + "' in " + roots.sysfs +
                            " (there: " + (seen.empty() ? "none" : seen) + ")",
                        true);
    }
  }
  const std::optional<std::string> name = read_text(dir_ + "/name");
  if (!name) {
    throw DeviceError(dir_ + ": not an IIO device (no name file)", true);
  }
  name_ = *name;
  device_number_ = fs::path(dir_).filename().string();
}

IioImu::Axis IioImu::axis(const std::string& kind, char which) const {
  const std::string stem = dir_ + "/in_" + kind + "_" + which;
  Axis a;
  a.raw_path = stem + "_raw";
  if (!fs::exists(a.raw_path)) {
    throw DeviceError(dir_ + " (" + name_ + "): no in_" + kind + "_" + which +
                          "_raw: the IMU needs accelerometer and gyroscope channels",
                      false);
  }
  const std::optional<double> scale = read_number(stem + "_scale").has_value()
                                          ? read_number(stem + "_scale")
                                          : read_number(dir_ + "/in_" + kind + "_scale");
  if (!scale) {
    throw DeviceError(dir_ + " (" + name_ + "): no readable in_" + kind + "_" + which +
                          "_scale or in_" + kind + "_scale",
                      false);
  }
  a.scale = *scale;
  const std::optional<double> offset = read_number(stem + "_offset").has_value()
                                           ? read_number(stem + "_offset")
                                           : read_number(dir_ + "/in_" + kind + "_offset");
  a.offset = offset.value_or(0.0);
  return a;
}

void IioImu::start_buffer(const IioRoots& roots) {
  const std::string scan = dir_ + "/scan_elements/";
  write_text(dir_ + "/buffer/enable", "0");  // the scan can only change while it is off
  const char* kinds[] = {"accel", "anglvel"};
  for (const char* kind : kinds) {
    for (const char which : {'x', 'y', 'z'}) {
      const std::string en = scan + "in_" + kind + "_" + which + "_en";
      if (!write_text(en, "1")) {
        throw DeviceError(en + ": cannot enable the channel", false);
      }
    }
  }
  if (fs::exists(scan + "in_timestamp_en")) {
    write_text(scan + "in_timestamp_en", "1");
  }
  if (fs::exists(dir_ + "/current_timestamp_clock")) {
    write_text(dir_ + "/current_timestamp_clock", "monotonic");  // as the cameras' stamps
  }
  if (fs::exists(dir_ + "/sampling_frequency")) {
    write_text(dir_ + "/sampling_frequency", std::to_string(params_.rate_hz));
  }
  if (!params_.trigger.empty() && !write_text(dir_ + "/trigger/current_trigger", params_.trigger)) {
    throw DeviceError(dir_ + "/trigger/current_trigger: cannot set '" + params_.trigger + "'",
                      false);
  }
  write_text(dir_ + "/buffer/length", "128");

  // Every enabled channel shapes the record, ours or not.
  for (const fs::directory_entry& entry : fs::directory_iterator(scan)) {
    const std::string file = entry.path().filename().string();
    if (file.size() < 4 || file.substr(file.size() - 3) != "_en" ||
        read_text(entry.path().string()).value_or("0") != "1") {
      continue;
    }
    IioScanChannel channel;
    channel.name = file.substr(0, file.size() - 3);
    const std::optional<double> index = read_number(scan + channel.name + "_index");
    const std::optional<std::string> type_text = read_text(scan + channel.name + "_type");
    const std::optional<IioScanType> type =
        type_text ? parse_iio_scan_type(*type_text) : std::nullopt;
    if (!index || !type) {
      throw DeviceError(scan + channel.name + "_index/_type: missing or not understood (" +
                            type_text.value_or("no type") + ")",
                        false);
    }
    channel.index = static_cast<int>(*index);
    channel.type = *type;
    channels_.push_back(channel);
  }
  record_bytes_ = layout_iio_scan(channels_);
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    for (std::size_t i = 0; i < 3; ++i) {
      const char which = "xyz"[i];
      if (channels_[c].name == std::string("in_accel_") + which) {
        accel_[i].scan_channel = static_cast<int>(c);
      }
      if (channels_[c].name == std::string("in_anglvel_") + which) {
        gyro_[i].scan_channel = static_cast<int>(c);
      }
    }
    if (channels_[c].name == "in_timestamp") {
      timestamp_channel_ = static_cast<int>(c);
    }
  }
  for (const Axis* a : {&accel_[0], &accel_[1], &accel_[2], &gyro_[0], &gyro_[1], &gyro_[2]}) {
    if (a->scan_channel < 0) {
      throw DeviceError(a->raw_path + ": its scan element did not enable", false);
    }
  }
  if (!write_text(dir_ + "/buffer/enable", "1")) {
    throw DeviceError(dir_ +
                          "/buffer/enable: cannot start the buffer (is a trigger set? "
                          "imu.trigger)",
                      false);
  }
  const std::string dev = roots.dev + "/" + device_number_;
  fd_ = ::open(dev.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    throw DeviceError(dev + ": cannot open: " + std::strerror(errno), true);
  }
  pending_.resize(record_bytes_ * 32);
}

bool IioImu::read(ImuSample& sample, int timeout_ms) {
  return buffered() ? read_buffered(sample, timeout_ms) : read_polled(sample, timeout_ms);
}

bool IioImu::read_buffered(ImuSample& sample, int timeout_ms) {
  if (pending_bytes_ < record_bytes_) {
    pollfd ready{fd_, POLLIN, 0};
    if (poll(&ready, 1, timeout_ms) <= 0) {
      return false;
    }
    const ssize_t got =
        ::read(fd_, pending_.data() + pending_bytes_, pending_.size() - pending_bytes_);
    if (got < 0 && (errno == EAGAIN || errno == EINTR)) {
      return false;
    }
    if (got <= 0) {
      throw DeviceError("/dev/" + device_number_ + " (" + name_ + "): " +
                            (got == 0 ? std::string("no more samples")
                                      : std::string("read failed: ") + std::strerror(errno)),
                        true);
    }
    pending_bytes_ += static_cast<std::size_t>(got);
    if (pending_bytes_ < record_bytes_) {
      return false;
    }
  }
  const std::span<const std::uint8_t> record(pending_.data(), record_bytes_);
  for (std::size_t i = 0; i < 3; ++i) {
    const Axis& a = accel_[i];
    const Axis& g = gyro_[i];
    sample.accel_m_s2[static_cast<int>(i)] =
        (static_cast<double>(
             iio_channel_value(record, channels_[static_cast<std::size_t>(a.scan_channel)])) +
         a.offset) *
        a.scale;
    sample.gyro_rad_s[static_cast<int>(i)] =
        (static_cast<double>(
             iio_channel_value(record, channels_[static_cast<std::size_t>(g.scan_channel)])) +
         g.offset) *
        g.scale;
  }
  sample.t_ns =
      timestamp_channel_ >= 0
          ? iio_channel_value(record, channels_[static_cast<std::size_t>(timestamp_channel_)])
          : monotonic_ns();
  pending_bytes_ -= record_bytes_;
  std::memmove(pending_.data(), pending_.data() + record_bytes_, pending_bytes_);
  return true;
}

bool IioImu::read_polled(ImuSample& sample, int timeout_ms) {
  const std::int64_t now = monotonic_ns();
  if (next_poll_ns_ == 0) {
    next_poll_ns_ = now;
  }
  const std::int64_t wait_ns = next_poll_ns_ - now;
  if (wait_ns > static_cast<std::int64_t>(timeout_ms) * 1'000'000) {
    return false;
  }
  if (wait_ns > 0) {
    const timespec pause{0, static_cast<long>(wait_ns)};
    nanosleep(&pause, nullptr);
  }
  // On a fixed grid of periods; a reader that fell behind restarts the grid from now
  // rather than reading a burst of stale values.
  const auto period_ns = static_cast<std::int64_t>(1e9 / params_.rate_hz);
  sample.t_ns = monotonic_ns();
  next_poll_ns_ += period_ns;
  if (next_poll_ns_ < sample.t_ns) {
    next_poll_ns_ = sample.t_ns + period_ns;
  }
  const auto value = [this](const Axis& a) {
    char text[32];
    const ssize_t got = pread(a.raw_fd, text, sizeof text - 1, 0);
    long long raw = 0;
    if (got <= 0 || std::from_chars(text, text + got, raw).ec != std::errc{}) {
      throw DeviceError(a.raw_path + " (" + name_ + "): cannot read", true);
    }
    return (static_cast<double>(raw) + a.offset) * a.scale;
  };
  for (std::size_t i = 0; i < 3; ++i) {
    sample.accel_m_s2[static_cast<int>(i)] = value(accel_[i]);
    sample.gyro_rad_s[static_cast<int>(i)] = value(gyro_[i]);
  }
  return true;
}

}  // namespace stepguard
