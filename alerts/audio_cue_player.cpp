#include "alerts/audio_cue_player.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "alerts/tone.h"
#include "pipeline/runtime/clock.h"

namespace stepguard {

namespace {

// The fault's falling two-tone: unlike any hazard beep, so "cannot see" is never taken for
// a warning.
constexpr double kFaultHighHz = 880.0;
constexpr double kFaultLowHz = 440.0;
constexpr double kFaultToneS = 0.15;
constexpr std::int64_t kReopenEveryNs = 1'000'000'000;

std::size_t frames_of(double seconds, int rate) {
  return static_cast<std::size_t>(std::lround(std::max(0.0, seconds) * rate));
}

std::chrono::steady_clock::time_point at_ns(std::int64_t ns) {
  return std::chrono::steady_clock::time_point(std::chrono::nanoseconds(ns));
}

}  // namespace

const std::vector<std::int16_t>& CuePhrases::for_fault(FaultKind kind) const {
  const std::vector<std::int16_t>* own = kind == FaultKind::kCannotSee     ? &blind
                                         : kind == FaultKind::kTooDark     ? &dark
                                         : kind == FaultKind::kStalled     ? &stall
                                         : kind == FaultKind::kCalibration ? &calibration
                                                                           : &fault;
  return own->empty() ? fault : *own;
}

const std::vector<std::int16_t>& CuePhrases::for_stairs(StairDirection direction) const {
  switch (direction) {
    case StairDirection::kUp:
      return stairs_up;
    case StairDirection::kDown:
      return stairs_down;
    case StairDirection::kPossible:
      return stairs_possible;
    case StairDirection::kNone:
      break;
  }
  static const std::vector<std::int16_t> none;
  return none;
}

AudioCuePlayer::AudioCuePlayer(const AudioParams& params, PcmOutput& output, CuePhrases phrases,
                               DeviceReport on_device)
    : params_(params),
      output_(output),
      phrases_(std::move(phrases)),
      on_device_(std::move(on_device)) {
  const int rate = params_.sample_rate_hz;
  const std::size_t beep = frames_of(params_.beep_s, rate);
  const std::size_t danger = phrases_.danger.size() + beep;
  std::size_t longest_fault_phrase = 0;
  for (const FaultKind kind : {FaultKind::kCamera, FaultKind::kCannotSee, FaultKind::kTooDark,
                               FaultKind::kStalled, FaultKind::kFrozen, FaultKind::kCalibration}) {
    longest_fault_phrase = std::max(longest_fault_phrase, phrases_.for_fault(kind).size());
  }
  const std::size_t fault = 2 * frames_of(kFaultToneS, rate) + longest_fault_phrase;
  const std::size_t stairs = std::max({phrases_.stairs_up.size(), phrases_.stairs_down.size(),
                                       phrases_.stairs_possible.size()}) +
                             2 * beep + 2;
  const std::size_t notice = 2 * frames_of(kFaultToneS, rate) + phrases_.imu_lost.size();
  clip_.assign(2 * (std::max({danger, fault, stairs, notice}) + 1), 0);
  period_frames_ = std::max<std::size_t>(1, frames_of(params_.period_ms / 1000.0, rate));
  period_.assign(2 * period_frames_, 0);
}

AudioCuePlayer::~AudioCuePlayer() {
  stop();
}

void AudioCuePlayer::start() {
  {
    std::lock_guard lock(mutex_);
    if (running_) {
      return;
    }
    running_ = true;
  }
  thread_ = std::thread([this] { run(); });
}

void AudioCuePlayer::stop() {
  {
    std::lock_guard lock(mutex_);
    running_ = false;
  }
  wake_.notify_all();
  if (thread_.joinable()) {
    thread_.join();
  }
}

void AudioCuePlayer::on_cue(const CueEvent& event, std::int64_t now_mono_ns) {
  {
    std::lock_guard lock(mutex_);
    pending_ = event;
    pending_mono_ns_ = now_mono_ns;
  }
  on_hazard(event.distance_m, event.side);
  wake_.notify_all();
}

void AudioCuePlayer::on_notice(Notice notice, std::int64_t /*now_mono_ns*/) {
  if (notice != Notice::kImuLost) {
    return;  // the audio lost: the motors tell it
  }
  {
    std::lock_guard lock(mutex_);
    imu_notice_pending_ = true;
  }
  wake_.notify_all();
}

void AudioCuePlayer::on_hazard(double distance_m, Side side) {
  distance_m_.store(distance_m, std::memory_order_relaxed);
  side_.store(side, std::memory_order_relaxed);
}

std::size_t AudioCuePlayer::append_tone(std::size_t at, double frequency_hz, double duration_s,
                                        double pan) {
  Tone tone;
  tone.frequency_hz = frequency_hz;
  tone.duration_s = duration_s;
  tone.amplitude = params_.volume;
  tone.pan = pan;
  return at + render_tone(tone, params_.sample_rate_hz,
                          std::span<std::int16_t>(clip_).subspan(std::min(2 * at, clip_.size())));
}

void AudioCuePlayer::start_sound(std::int64_t start_ns, bool first) {
  clip_frames_ = 0;
  clip_at_ = 0;
  const double pan = side_pan(side_.load(std::memory_order_relaxed));
  const double pitch = beep_pitch_hz(params_, distance_m_.load(std::memory_order_relaxed));
  const std::span<std::int16_t> clip(clip_);
  double repeat_s = 0.0;
  switch (cue_) {
    case Cue::kDanger:
      // A danger that flickers off and on is not announced again each time: the phrase
      // is rationed by phrase_cooldown_s, the beeps are not.
      if (first && params_.speak &&
          (danger_phrase_ns_ < 0 ||
           static_cast<double>(start_ns - danger_phrase_ns_) >= params_.phrase_cooldown_s * 1e9)) {
        clip_frames_ = render_phrase(phrases_.danger, params_.volume, clip);
        danger_phrase_ns_ = start_ns;
      }
      clip_frames_ = append_tone(clip_frames_, pitch, params_.beep_s, pan);
      repeat_s = params_.danger_repeat_s;
      break;
    case Cue::kWarning:
      clip_frames_ = append_tone(0, pitch, params_.beep_s, pan);
      repeat_s = params_.warning_repeat_s;
      break;
    case Cue::kStairs:
    case Cue::kObstacle: {
      // A staircase is named first (once: its repeats are the beeps).
      std::size_t at = 0;
      if (cue_ == Cue::kStairs && first && params_.speak) {
        at = render_phrase(phrases_.for_stairs(stairs_), params_.volume, clip);
      }
      // The navigation paper's sound map (section 6): pitch by distance, in the ear of the
      // obstacle's side; two short beeps, so that it is not heard as a drop-off warning.
      const double short_s = params_.beep_s / 2.0;
      clip_frames_ = append_tone(at, pitch, short_s, pan);
      const auto gap = static_cast<std::size_t>(short_s * params_.sample_rate_hz);
      std::fill_n(
          clip_.begin() + static_cast<std::ptrdiff_t>(std::min(2 * clip_frames_, clip_.size())),
          std::min(2 * gap, clip_.size() - std::min(2 * clip_frames_, clip_.size())), 0);
      clip_frames_ = append_tone(clip_frames_ + gap, pitch, short_s, pan);
      repeat_s = params_.obstacle_repeat_s;
      break;
    }
    case Cue::kFault:
      clip_frames_ = append_tone(0, kFaultHighHz, kFaultToneS, 0.0);
      clip_frames_ = append_tone(clip_frames_, kFaultLowHz, kFaultToneS, 0.0);
      if (params_.speak) {
        clip_frames_ += render_phrase(phrases_.for_fault(fault_), params_.volume,
                                      clip.subspan(std::min(2 * clip_frames_, clip.size())));
      }
      repeat_s = params_.fault_repeat_s;
      break;
    case Cue::kNone:
      return;
  }
  ++sounds_started_;
  // Repeats are spaced start to start; after a phrase, the first beep's period starts at
  // the phrase's end.
  const auto sound_ns =
      static_cast<std::int64_t>(1e9 * static_cast<double>(clip_frames_) / params_.sample_rate_hz);
  const auto repeat_ns = static_cast<std::int64_t>(repeat_s * 1e9);
  const auto beep_ns = static_cast<std::int64_t>(params_.beep_s * 1e9);
  next_sound_ns_ = cue_ == Cue::kDanger
                       ? start_ns + std::max(repeat_ns, sound_ns - beep_ns + repeat_ns)
                       : start_ns + std::max(repeat_ns, sound_ns);
}

void AudioCuePlayer::start_notice(std::int64_t start_ns) {
  // Rising, where the fault's two-tone falls: the device still sees.
  clip_at_ = 0;
  clip_frames_ = append_tone(0, kFaultLowHz, kFaultToneS, 0.0);
  clip_frames_ = append_tone(clip_frames_, kFaultHighHz, kFaultToneS, 0.0);
  if (params_.speak) {
    clip_frames_ += render_phrase(
        phrases_.imu_lost, params_.volume,
        std::span<std::int16_t>(clip_).subspan(std::min(2 * clip_frames_, clip_.size())));
  }
  notice_playing_ = true;
  imu_notice_waiting_ = false;
  const auto sound_ns =
      static_cast<std::int64_t>(1e9 * static_cast<double>(clip_frames_) / params_.sample_rate_hz);
  next_sound_ns_ = std::max(next_sound_ns_, start_ns + sound_ns);
}

void AudioCuePlayer::play_period(std::int64_t now_ns) {
  const std::size_t from_clip = std::min(period_frames_, clip_frames_ - clip_at_);
  std::copy_n(clip_.begin() + static_cast<std::ptrdiff_t>(2 * clip_at_), 2 * from_clip,
              period_.begin());
  std::fill(period_.begin() + static_cast<std::ptrdiff_t>(2 * from_clip), period_.end(), 0);
  if (cue_mono_ns_ >= 0 && clip_at_ == 0 && from_clip > 0) {
    const double queued_s = static_cast<double>(output_.queued_frames()) / params_.sample_rate_hz;
    latency_.record(now_ns - cue_mono_ns_ + static_cast<std::int64_t>(queued_s * 1e9));
    cue_mono_ns_ = -1;
  }
  clip_at_ += from_clip;
  output_.write(period_);
  stream_ns_ +=
      static_cast<std::int64_t>(1e9 * static_cast<double>(period_frames_) / params_.sample_rate_hz);
}

void AudioCuePlayer::wait_for_device() {
  std::unique_lock lock(mutex_);
  while (running_) {
    wake_.wait_until(lock, at_ns(monotonic_ns() + kReopenEveryNs), [this] { return !running_; });
    if (!running_) {
      return;
    }
    lock.unlock();
    try {
      output_.reopen();
      on_device_("audio device back", true);
      lock.lock();
      return;
    } catch (const AudioError&) {
      // Still gone: try again in a second.
    }
    lock.lock();
  }
}

void AudioCuePlayer::run() {
  const auto period_ns =
      static_cast<std::int64_t>(1e9 * static_cast<double>(period_frames_) / params_.sample_rate_hz);
  // Two periods ahead of the ear: enough to ride out a late wake-up, little enough that a
  // new cue is heard within about 2 x period_ms.
  const std::int64_t lead_ns = 2 * period_ns;
  try {
    output_.reopen();
  } catch (const AudioError& e) {
    on_device_(e.what(), false);
    wait_for_device();
  }
  stream_ns_ = monotonic_ns();
  std::unique_lock lock(mutex_);
  while (running_) {
    std::optional<CueEvent> event;
    std::int64_t event_mono_ns = 0;
    event.swap(pending_);
    event_mono_ns = pending_mono_ns_;
    imu_notice_waiting_ = imu_notice_waiting_ || imu_notice_pending_;
    imu_notice_pending_ = false;
    lock.unlock();
    try {
      std::int64_t now = monotonic_ns();
      if (notice_playing_ && clip_at_ >= clip_frames_) {
        notice_playing_ = false;
        notices_told_.fetch_add(1, std::memory_order_relaxed);
      }
      if (event && notice_playing_ && event->cue == Cue::kNone) {
        // Nothing ahead, still: the notice plays on.
        cue_ = Cue::kNone;
        fault_ = event->fault;
        stairs_ = event->stairs;
        quiet_ = event->quiet;
        cue_mono_ns_ = -1;
      } else if (event) {
        // Whatever is still queued of the old cue is not heard: the new one cuts in. A
        // notice cut off is told again in full later.
        output_.discard();
        if (notice_playing_) {
          notice_playing_ = false;
          imu_notice_waiting_ = true;
        }
        // A fault that changes its kind (blind, then the cameras gone) is a new message.
        // So is a staircase that turns out to go the other way.
        const bool same_cue =
            event->cue == event->previous && event->fault == fault_ && event->stairs == stairs_;
        cue_ = event->cue;
        fault_ = event->fault;
        stairs_ = event->stairs;
        quiet_ = event->quiet;
        cue_mono_ns_ = cue_ == Cue::kNone || same_cue ? -1 : event_mono_ns;
        stream_ns_ = now;
        clip_at_ = clip_frames_ = 0;
        if (!quiet_) {
          // A new cue is told in full; a user moving again after standing still hears the
          // held cue's beep at once, without its phrase.
          start_sound(stream_ns_, !same_cue);
        }
      } else if (clip_at_ >= clip_frames_ && imu_notice_waiting_ && cue_ == Cue::kNone) {
        start_notice(std::max(stream_ns_, now));
      } else if (clip_at_ >= clip_frames_ && cue_ != Cue::kNone && !quiet_ &&
                 stream_ns_ >= next_sound_ns_) {
        start_sound(stream_ns_, false);
      }
      if (stream_ns_ < now) {
        stream_ns_ = now;  // the device ran dry (or we are starting): restart the clock
      }
      play_period(now);
    } catch (const AudioError& e) {
      on_device_(e.what(), false);
      wait_for_device();
      clip_at_ = clip_frames_;  // what was playing is lost; the cue sounds again when due
      if (notice_playing_) {
        notice_playing_ = false;
        imu_notice_waiting_ = true;
      }
      stream_ns_ = monotonic_ns();
      next_sound_ns_ = stream_ns_;
    }
    lock.lock();
    wake_.wait_until(lock, at_ns(stream_ns_ - lead_ns),
                     [this] { return !running_ || pending_.has_value(); });
  }
}

}  // namespace stepguard
