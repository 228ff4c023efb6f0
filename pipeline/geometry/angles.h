#pragma once

#include <numbers>

namespace stepguard {

// Degrees in a radian: the parameters and the reports give angles in degrees, the maths
// works in radians.
inline constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;

}  // namespace stepguard
