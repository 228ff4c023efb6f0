#pragma once

#include <memory>
#include <string>

#include "alerts/pcm_output.h"

struct _snd_pcm;

namespace stepguard {

// Interleaved S16 stereo playback into an ALSA PCM by name ("default", "hw:0", "plughw:1",
// or any PCM an asoundrc defines), at a fixed rate, with a buffer of four periods so that
// what is queued, and so the delay of a new cue, stays short. ALSA resamples when the
// device cannot run at the rate itself.
class AlsaPlayback : public PcmOutput {
 public:
  // Names the device; reopen() opens it (and throws AudioError naming it when it cannot be
  // opened or set up), so a device missing at start is a fault the player retries.
  AlsaPlayback(std::string device, int sample_rate_hz, int period_ms);
  ~AlsaPlayback() override;

  void write(std::span<const std::int16_t> stereo) override;
  void discard() override;
  std::int64_t queued_frames() override;
  void reopen() override;

  const std::string& device() const { return device_; }

 private:
  void open();
  void close();
  [[noreturn]] void fail(const char* what, int error) const;

  std::string device_;
  int sample_rate_hz_;
  int period_ms_;
  _snd_pcm* pcm_ = nullptr;
};

}  // namespace stepguard
