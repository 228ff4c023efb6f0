#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "config/config.h"

namespace stepguard {

// What `stepguard bench --stages` measures.
struct StageBenchRequest {
  std::vector<std::pair<int, int>> resolutions{{102, 76}, {160, 120}, {320, 240}, {640, 480}};
  std::vector<MatcherEngine> engines{MatcherEngine::kGuidedBm, MatcherEngine::kOpenCvBm,
                                     MatcherEngine::kOpenCvSgbm};
  std::uint64_t frames = 60;  // frames read into memory and run through every variant
  // How many times slower the board is than the machine measuring, for the verdict against
  // the stages' budgets (daemon/tools/stage_budgets.h); 0: none given, headroom only. On the board
  // itself it is 1.
#if defined(__arm__)
  double board_factor = 1.0;
#else
  double board_factor = 0.0;
#endif
};

// The per-stage benchmark of issue 9: the recording's frames decoded into memory once,
// then, on one thread, for every resolution and matcher engine, each frame's rectify,
// match, ground (fit and track) and drop-off classification timed separately; prints the
// median and p99 ms of each stage and of their sum, and the share of the disparity range
// the matcher searched. The first 5 frames of each run warm caches and the ground tracker
// and are not counted. scripts/instructions runs it under callgrind for instructions per
// frame. Then each stage's headroom against its budget on the board and, with a board
// factor, the verdict. Returns the exit status: 1 when a variant fails or a stage is over.
int run_stage_bench(const Config& config, const StageBenchRequest& request);

}  // namespace stepguard
