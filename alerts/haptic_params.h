#pragma once

#include <string>

namespace stepguard {

// Vibration motors on GPIO lines (robotic-sensing-partially-sighted.txt, section 6: belt
// motors ahead and to either side). A hazard is felt on its side's motor (the centre one,
// or both sides when there is none); a danger is continuous, a warning pulses faster as
// the edge nears, a fault has a rhythm of its own on every motor.
struct HapticParams {
  bool enabled = true;             // drive the motors (stepguard replay only with --haptics)
  std::string chip = "gpiochip0";  // GPIO chip: name, number or /dev/gpiochipN
  int left_line = -1;              // line offset of the left motor; -1 = none
  int centre_line = -1;            // of the centre motor
  int right_line = -1;             // of the right motor
  bool active_low = false;         // a motor runs when its line is low
  double pulse_s = 0.10;           // one warning pulse
  double near_period_s = 0.25;     // warning pulse period at the danger distance
  double far_period_s = 0.80;      // warning pulse period at the warning distance
};

}  // namespace stepguard
