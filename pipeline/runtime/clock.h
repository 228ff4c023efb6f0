#pragma once

#include <cstdint>
#include <ctime>

namespace stepguard {

// CLOCK_MONOTONIC in nanoseconds: the clock V4L2 stamps frames with, and the one every
// latency in the pipeline is measured on.
inline std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// A duration in seconds (a config value) as nanoseconds of that clock.
inline std::int64_t seconds_to_ns(double s) {
  return static_cast<std::int64_t>(s * 1e9);
}

}  // namespace stepguard
