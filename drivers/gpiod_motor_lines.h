#pragma once

#include <array>
#include <string>

#include "alerts/haptic_params.h"
#include "alerts/motor_lines.h"

struct gpiod_chip;
struct gpiod_line;

namespace stepguard {

// The motors' lines through libgpiod 1.6 (the GPIO character device): the chip by name,
// number or path, each fitted motor's line requested as an output with consumer
// "stepguard", low (motor off) at first, active-low when the config says so. A line
// another program holds is a GpioError naming it and its holder. The lines are driven low
// and released on destruction, and driven low by a handler of the fatal signals (SIGSEGV,
// SIGBUS, SIGFPE, SIGILL, SIGABRT) before the process dies of one. One instance per
// process holds the handler.
class GpiodMotorLines : public MotorLines {
 public:
  explicit GpiodMotorLines(const HapticParams& params);
  ~GpiodMotorLines() override;

  GpiodMotorLines(const GpiodMotorLines&) = delete;
  GpiodMotorLines& operator=(const GpiodMotorLines&) = delete;

  std::uint8_t fitted() const override { return fitted_; }
  void set(std::uint8_t on) override;

 private:
  void release();  // drives the lines low, releases them and closes the chip

  std::string chip_name_;
  gpiod_chip* chip_ = nullptr;
  std::array<gpiod_line*, 3> lines_{};  // left, centre, right; null when not fitted
  std::array<int, 3> offsets_{};
  std::uint8_t fitted_ = 0;
};

}  // namespace stepguard
