#include "pipeline/runtime/latency_recorder.h"

#include <algorithm>
#include <cmath>

namespace stepguard {

LatencySummary LatencyRecorder::summarise() const {
  LatencySummary summary;
  summary.count = count_;
  const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(count_, samples_.size()));
  if (n == 0) {
    return summary;
  }
  std::vector<std::int64_t> sorted(samples_.begin(), samples_.begin() + static_cast<long>(n));
  std::sort(sorted.begin(), sorted.end());
  const auto at = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(n))) - 1;
    return static_cast<double>(sorted[std::min(i, n - 1)]) / 1e6;
  };
  summary.median_ms = at(0.5);
  summary.p99_ms = at(0.99);
  summary.max_ms = static_cast<double>(sorted.back()) / 1e6;
  return summary;
}

}  // namespace stepguard
