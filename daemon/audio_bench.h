#pragma once

#include <cstdint>

#include "config/config.h"

namespace stepguard {

// Plays `cue_changes` cue changes (warning, danger, fault, none in turn, a quarter second
// or so apart) through audio.device and prints the delay from each change to its first
// sample leaving the device (the write time plus what the device had queued ahead), median
// and p99. Returns the exit status.
int run_audio_bench(const Config& config, std::uint64_t cue_changes);

}  // namespace stepguard
