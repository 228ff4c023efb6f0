#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>

namespace stepguard {

// A sound device that failed or cannot be opened; the message names it.
class AudioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where cue sounds go: an ALSA device in the service (drivers/alsa_playback.h), anything
// that takes interleaved S16 stereo frames at the player's sample rate.
class PcmOutput {
 public:
  virtual ~PcmOutput() = default;

  // Queues frames, blocking while the device's buffer is full; throws AudioError when
  // the device fails.
  virtual void write(std::span<const std::int16_t> stereo) = 0;

  // Discards what is queued and not yet heard, so a more urgent cue cuts in at once.
  virtual void discard() = 0;

  // Frames queued ahead of the next write: how long until it is heard.
  virtual std::int64_t queued_frames() = 0;

  // Opens the device, at start and again after a failure; throws AudioError while it is
  // missing.
  virtual void reopen() = 0;
};

}  // namespace stepguard
