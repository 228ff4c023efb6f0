#pragma once

#include <cstdint>

#include "config/config.h"

namespace stepguard {

// Plays `cue_changes` cue changes (warning, danger, fault, none in turn, a quarter second
// or so apart) through audio.device and prints the delay from each change to its first
// sample leaving the device (the write time plus what the device had queued ahead), median
// and p99. Returns the exit status.
int run_audio_bench(const Config& config, std::uint64_t cue_changes);

// The same for the motors on haptics.chip: the delay from each cue change to the first
// line edge for it (warning, danger, fault, none in turn). Returns the exit status (1 when
// the lines cannot be had, with the reason on stderr).
int run_haptic_bench(const Config& config, std::uint64_t cue_changes);

}  // namespace stepguard
