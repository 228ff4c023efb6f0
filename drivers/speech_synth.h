#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace stepguard {

// Speaks `text` with espeak-ng's `language` voice into mono S16 samples at sample_rate_hz
// (espeak-ng's own 22050 Hz, resampled otherwise), with the silence espeak-ng puts before
// and after a phrase trimmed, so that a phrase starts as soon as it is played. Done once at
// start: espeak-ng is neither fast nor thread-safe. Throws AudioError when espeak-ng or the
// voice is missing; an empty text gives no samples.
std::vector<std::int16_t> synthesise_phrase(const std::string& text, const std::string& language,
                                            int sample_rate_hz);

}  // namespace stepguard
