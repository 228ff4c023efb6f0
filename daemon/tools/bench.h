#pragma once

#include <string>
#include <vector>

#include "config/config.h"

namespace stepguard {

// What `stepguard bench` measures.
struct BenchRequest {
  std::vector<std::pair<int, int>> resolutions{{102, 76}, {320, 240}, {640, 480}};
  std::uint64_t fast_frames = 0;     // frames of the as-fast-as-possible pass; 0 = all
  std::uint64_t paced_frames = 100;  // frames of the pass paced at the recorded rate; 0 = none
  std::uint64_t audio_cues = 0;      // cue changes played through audio.device; 0 = none
  std::uint64_t haptic_cues = 0;     // cue changes played on the motors; 0 = none
};

// Runs the pipeline over the configured recording at each resolution, each in a child
// process of its own so that its peak RSS is its own, and prints per resolution: frames/s,
// per-stage median and p99, end-to-end latency from capture to cue, dropped frames and
// peak RSS. Returns the exit status.
int run_bench(const Config& config, const BenchRequest& request);

}  // namespace stepguard
