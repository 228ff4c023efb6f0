#pragma once

// The boundary no GPIO chip reaches in this container: motor lines recorded with their
// times. (The libgpiod backend is built and run on the device VM's recording GPIO chip.)

#include <cstdint>
#include <mutex>
#include <utility>
#include <vector>

#include "alerts/haptic_pattern.h"
#include "alerts/motor_lines.h"
#include "pipeline/runtime/clock.h"

namespace stepguard::testing {

class RecordedLines : public MotorLines {
 public:
  std::uint8_t fitted() const override { return kLeftMotor | kRightMotor; }
  void set(std::uint8_t on) override {
    std::lock_guard lock(mutex);
    edges.emplace_back(monotonic_ns(), on);
  }
  std::mutex mutex;
  std::vector<std::pair<std::int64_t, std::uint8_t>> edges;  // (CLOCK_MONOTONIC ns, motors on)
};

}  // namespace stepguard::testing
