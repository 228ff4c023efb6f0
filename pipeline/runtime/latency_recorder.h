#pragma once

#include <cstdint>
#include <vector>

namespace stepguard {

// Median and 99th percentile of a set of durations.
struct LatencySummary {
  std::uint64_t count = 0;
  double median_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
};

// Keeps the last `capacity` durations of one stage in a ring allocated once, written by a
// single thread; summarise() is for after that thread has stopped (or from the same one).
class LatencyRecorder {
 public:
  explicit LatencyRecorder(std::size_t capacity = 8192) : samples_(capacity) {}

  void record(std::int64_t duration_ns) {
    samples_[static_cast<std::size_t>(count_ % samples_.size())] = duration_ns;
    ++count_;
  }

  std::uint64_t count() const { return count_; }

  LatencySummary summarise() const;

 private:
  std::vector<std::int64_t> samples_;
  std::uint64_t count_ = 0;
};

}  // namespace stepguard
