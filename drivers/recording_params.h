#pragma once

#include <cstdint>

namespace stepguard {

// What a recording reader does with a frame it cannot use.
enum class BadFramePolicy : std::uint8_t {
  kFail,  // stop with an error naming the file and row
  kSkip,  // skip the frame, count it and log it
};

// Reading EuRoC/ASL-layout recordings.
struct RecordingParams {
  double pair_tolerance_ms = 2.0;  // left and right frames further apart than this are unpaired
  BadFramePolicy on_bad_frame = BadFramePolicy::kFail;
};

}  // namespace stepguard
