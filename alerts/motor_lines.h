#pragma once

#include <cstdint>
#include <stdexcept>

namespace stepguard {

// A GPIO chip or line that cannot be had: missing, or held by another program. The message
// names the chip, the line and, when known, who holds it.
class GpioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The vibration motors' output lines (drivers/gpiod_motor_lines.h on a board).
class MotorLines {
 public:
  virtual ~MotorLines() = default;

  // Which motors are fitted (MotorBit mask).
  virtual std::uint8_t fitted() const = 0;

  // Runs the motors in `on` (MotorBit mask), stops the others; throws GpioError.
  virtual void set(std::uint8_t on) = 0;
};

}  // namespace stepguard
