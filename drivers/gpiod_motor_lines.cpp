#include "drivers/gpiod_motor_lines.h"

#include <gpiod.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>

#include "alerts/haptic_pattern.h"

namespace stepguard {

namespace {

constexpr const char* kConsumer = "stepguard";
constexpr std::uint8_t kBits[3] = {kLeftMotor, kCentreMotor, kRightMotor};
constexpr const char* kNames[3] = {"left", "centre", "right"};

// The motor lines of the process, for the fatal-signal handler: a crash must not leave a
// motor running. Setting a line is one ioctl on the line's file descriptor, which a
// signal handler may do.
std::atomic<std::array<gpiod_line*, 3>*> g_crash_lines{nullptr};
constexpr int kFatalSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};

extern "C" void stop_motors_and_die(int signal) {
  if (std::array<gpiod_line*, 3>* lines = g_crash_lines.load()) {
    for (gpiod_line* line : *lines) {
      if (line != nullptr) {
        gpiod_line_set_value(line, 0);
      }
    }
  }
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

}  // namespace

GpiodMotorLines::GpiodMotorLines(const HapticParams& params) : chip_name_(params.chip) {
  offsets_ = {params.left_line, params.centre_line, params.right_line};
  bool any = false;
  for (const int offset : offsets_) {
    any = any || offset >= 0;
  }
  if (!any) {
    throw GpioError(
        "haptics: no motor line configured (haptics.left_line, centre_line, "
        "right_line)");
  }
  chip_ = gpiod_chip_open_lookup(chip_name_.c_str());
  if (chip_ == nullptr) {
    throw GpioError("haptics: GPIO chip " + chip_name_ + ": cannot open: " + std::strerror(errno));
  }
  const int flags = params.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  for (std::size_t m = 0; m < 3; ++m) {
    if (offsets_[m] < 0) {
      continue;
    }
    const std::string what = "haptics: GPIO chip " + chip_name_ + " line " +
                             std::to_string(offsets_[m]) + " (" + kNames[m] + " motor)";
    gpiod_line* line = gpiod_chip_get_line(chip_, static_cast<unsigned>(offsets_[m]));
    if (line == nullptr) {
      const int error = errno;
      const unsigned lines = gpiod_chip_num_lines(chip_);
      release();
      throw GpioError(what + ": no such line (the chip has " + std::to_string(lines) +
                      "): " + std::strerror(error));
    }
    if (gpiod_line_request_output_flags(line, kConsumer, flags, 0) != 0) {
      const int error = errno;
      gpiod_line_update(line);  // the holder, as the kernel has it now
      const char* holder = gpiod_line_consumer(line);
      std::string message = what + ": cannot request it";
      if (error == EBUSY) {
        message += ": held by " + std::string(holder != nullptr ? holder : "another program");
      } else {
        message += std::string(": ") + std::strerror(error);
      }
      release();
      throw GpioError(message);
    }
    lines_[m] = line;
    fitted_ = static_cast<std::uint8_t>(fitted_ | kBits[m]);
  }
  g_crash_lines.store(&lines_);
  for (const int signal : kFatalSignals) {
    std::signal(signal, &stop_motors_and_die);
  }
}

GpiodMotorLines::~GpiodMotorLines() {
  release();
}

void GpiodMotorLines::release() {
  std::array<gpiod_line*, 3>* mine = &lines_;
  if (g_crash_lines.compare_exchange_strong(mine, nullptr)) {
    for (const int signal : kFatalSignals) {
      std::signal(signal, SIG_DFL);
    }
  }
  for (gpiod_line*& line : lines_) {
    if (line != nullptr) {
      gpiod_line_set_value(line, 0);
      gpiod_line_release(line);
      line = nullptr;
    }
  }
  if (chip_ != nullptr) {
    gpiod_chip_close(chip_);
    chip_ = nullptr;
  }
}

void GpiodMotorLines::set(std::uint8_t on) {
  for (std::size_t m = 0; m < 3; ++m) {
    if (lines_[m] != nullptr &&
        gpiod_line_set_value(lines_[m], (on & kBits[m]) != 0 ? 1 : 0) != 0) {
      throw GpioError("haptics: GPIO chip " + chip_name_ + " line " + std::to_string(offsets_[m]) +
                      ": cannot set it: " + std::strerror(errno));
    }
  }
}

}  // namespace stepguard
