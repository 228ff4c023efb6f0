#include "drivers/alsa_playback.h"

#include <alsa/asoundlib.h>

#include <cerrno>

namespace stepguard {

AlsaPlayback::AlsaPlayback(std::string device, int sample_rate_hz, int period_ms)
    : device_(std::move(device)), sample_rate_hz_(sample_rate_hz), period_ms_(period_ms) {}

AlsaPlayback::~AlsaPlayback() {
  close();
}

void AlsaPlayback::fail(const char* what, int error) const {
  throw AudioError("audio device " + device_ + ": " + what + ": " + snd_strerror(error));
}

void AlsaPlayback::open() {
  snd_pcm_t* pcm = nullptr;
  if (const int e = snd_pcm_open(&pcm, device_.c_str(), SND_PCM_STREAM_PLAYBACK, 0); e < 0) {
    fail("cannot open", e);
  }
  // Four periods of buffer: latency (the delay of a new cue) stays near two of them, as the
  // player keeps about two queued.
  const auto latency_us = static_cast<unsigned>(4 * period_ms_ * 1000);
  if (const int e = snd_pcm_set_params(pcm, SND_PCM_FORMAT_S16_LE, SND_PCM_ACCESS_RW_INTERLEAVED, 2,
                                       static_cast<unsigned>(sample_rate_hz_), 1, latency_us);
      e < 0) {
    snd_pcm_close(pcm);
    fail("cannot play 16-bit stereo at the configured rate", e);
  }
  pcm_ = pcm;
}

void AlsaPlayback::close() {
  if (pcm_ != nullptr) {
    // What is queued is played out (at most the four-period buffer), not cut.
    snd_pcm_drain(pcm_);
    snd_pcm_close(pcm_);
    pcm_ = nullptr;
  }
}

void AlsaPlayback::write(std::span<const std::int16_t> stereo) {
  if (pcm_ == nullptr) {
    throw AudioError("audio device " + device_ + ": not open");
  }
  auto frames = static_cast<snd_pcm_uframes_t>(stereo.size() / 2);
  const std::int16_t* at = stereo.data();
  while (frames > 0) {
    snd_pcm_sframes_t written = snd_pcm_writei(pcm_, at, frames);
    if (written == -EAGAIN) {
      continue;
    }
    if (written < 0) {
      // An underrun (-EPIPE) or a suspend (-ESTRPIPE) is recovered; anything else, such as
      // a device unplugged (-ENODEV), is a failure.
      const int e = snd_pcm_recover(pcm_, static_cast<int>(written), 1);
      if (e < 0) {
        fail("playback failed", e);
      }
      continue;
    }
    frames -= static_cast<snd_pcm_uframes_t>(written);
    at += 2 * written;
  }
}

void AlsaPlayback::discard() {
  if (pcm_ == nullptr) {
    return;
  }
  snd_pcm_drop(pcm_);
  if (const int e = snd_pcm_prepare(pcm_); e < 0) {
    fail("cannot restart after discarding", e);
  }
}

std::int64_t AlsaPlayback::queued_frames() {
  snd_pcm_sframes_t delay = 0;
  if (pcm_ == nullptr || snd_pcm_delay(pcm_, &delay) < 0 || delay < 0) {
    return 0;
  }
  return delay;
}

void AlsaPlayback::reopen() {
  close();
  open();
}

}  // namespace stepguard
