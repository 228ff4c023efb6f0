#pragma once

// Extra time the paced (real-time) walk tests allow in sanitizer builds.
//
// Under ASan or TSan the pipeline runs several times slower: at 640x480 frames are dropped
// and a cue's k-of-n confirmation and release_m frames stretch over more wall time. Those
// builds are there to find memory errors and races on the same paths; the latency bounds
// themselves are asserted by the release build (and measured by `stepguard bench`).
namespace stepguard::testing {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr double kTimingSlack_s = 1.5;
#else
inline constexpr double kTimingSlack_s = 0.0;
#endif

}  // namespace stepguard::testing
