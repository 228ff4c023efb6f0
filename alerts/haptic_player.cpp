#include "alerts/haptic_player.h"

#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <limits>

#include "pipeline/runtime/clock.h"

namespace stepguard {

HapticPlayer::HapticPlayer(const HapticParams& params, const PulseRange& range, MotorLines& lines,
                           ErrorReport on_error)
    : params_(params), range_(range), lines_(lines), on_error_(std::move(on_error)) {}

HapticPlayer::~HapticPlayer() {
  stop();
}

void HapticPlayer::start() {
  {
    std::lock_guard lock(mutex_);
    if (running_) {
      return;
    }
    running_ = true;
  }
  thread_ = std::thread([this] { run(); });
}

void HapticPlayer::stop() {
  {
    std::lock_guard lock(mutex_);
    running_ = false;
  }
  wake_.notify_all();
  if (thread_.joinable()) {
    thread_.join();
  }
}

void HapticPlayer::on_cue(const CueEvent& event, std::int64_t now_mono_ns) {
  on_hazard(event.distance_m, event.side);
  {
    std::lock_guard lock(mutex_);
    pending_ = event;
    pending_mono_ns_ = now_mono_ns;
  }
  wake_.notify_all();
}

void HapticPlayer::on_notice(Notice notice, std::int64_t /*now_mono_ns*/) {
  if (notice == Notice::kNone) {
    return;
  }
  {
    std::lock_guard lock(mutex_);
    pending_notices_ |= static_cast<std::uint8_t>(1u << static_cast<unsigned>(notice));
    ++notice_requests_;
  }
  wake_.notify_all();
}

void HapticPlayer::on_hazard(double distance_m, Side side) {
  distance_m_.store(distance_m, std::memory_order_relaxed);
  side_.store(side, std::memory_order_relaxed);
}

void HapticPlayer::drive(std::uint8_t on) {
  try {
    lines_.set(on);
    driven_ = on;
    failing_ = false;
  } catch (const GpioError& e) {
    if (!failing_) {
      on_error_(e.what());
    }
    failing_ = true;
  }
}

void HapticPlayer::run() {
  // Above every vision thread: an edge late by a frame is a step closer to the edge.
  sched_param priority{};
  priority.sched_priority = 20;
  realtime_ = pthread_setschedparam(pthread_self(), SCHED_FIFO, &priority) == 0;

  HapticCommand command;
  std::int64_t cue_mono_ns = -1;  // a change whose first edge is still due
  std::uint64_t notice_requests_seen = 0;
  std::unique_lock lock(mutex_);
  while (running_) {
    if (pending_) {
      // A cue held quietly (the user stands still before it) leaves the motors off until
      // they move again; then its pattern starts afresh.
      command.cue = pending_->quiet ? Cue::kNone : pending_->cue;
      command.fault = pending_->fault;
      told_cue_ = pending_->cue;
      command.start_ns = monotonic_ns();
      cue_mono_ns =
          command.cue == Cue::kNone || pending_->cue == pending_->previous ? -1 : pending_mono_ns_;
      pending_.reset();
    }
    notice_requests_seen = notice_requests_;
    const std::int64_t now = monotonic_ns();
    if (notice_ != Notice::kNone && now >= notice_start_ns_ + notice_length_ns(notice_)) {
      notice_ = Notice::kNone;
      notices_felt_.fetch_add(1, std::memory_order_relaxed);
      command.start_ns = now;  // the cue's pattern starts afresh after the notice
    }
    // A notice is felt only while nothing lies ahead (the arbiter's cue none, held quietly
    // or not): any cue cuts it off, and it is felt again in full once clear, since half a
    // rhythm says nothing.
    const bool cue_on = told_cue_ != Cue::kNone;
    if (notice_ != Notice::kNone && cue_on) {
      pending_notices_ |= static_cast<std::uint8_t>(1u << static_cast<unsigned>(notice_));
      notice_ = Notice::kNone;
    }
    if (notice_ == Notice::kNone && !cue_on && pending_notices_ != 0) {
      // The IMU and the audio in turn, so that neither is starved by the other's repeats.
      for (const Notice notice :
           {next_notice_,
            next_notice_ == Notice::kImuLost ? Notice::kAudioLost : Notice::kImuLost}) {
        const auto bit = static_cast<std::uint8_t>(1u << static_cast<unsigned>(notice));
        if ((pending_notices_ & bit) != 0) {
          pending_notices_ = static_cast<std::uint8_t>(pending_notices_ & ~bit);
          notice_ = notice;
          notice_start_ns_ = now;
          next_notice_ = notice == Notice::kImuLost ? Notice::kAudioLost : Notice::kImuLost;
          break;
        }
      }
    }
    lock.unlock();
    command.side = side_.load(std::memory_order_relaxed);
    command.distance_m = distance_m_.load(std::memory_order_relaxed);
    const MotorState state = notice_ != Notice::kNone
                                 ? notice_state(notice_, lines_.fitted(), notice_start_ns_, now)
                                 : motor_state(params_, range_, lines_.fitted(), command, now);
    if (state.on != driven_ || failing_) {
      drive(state.on);
    }
    // Felt once the motors run for it (they may already have been running). A cue that
    // waits behind a notice is not a measure of the way to the motors.
    if (notice_ != Notice::kNone) {
      cue_mono_ns = -1;
    }
    if (cue_mono_ns >= 0 && state.on != 0 && !failing_) {
      latency_.record(monotonic_ns() - cue_mono_ns);
      cue_mono_ns = -1;
    }
    lock.lock();
    // A notice waiting for a cue to end wakes nobody; a new one does.
    const auto woken = [this, notice_requests_seen] {
      return !running_ || pending_.has_value() || notice_requests_ != notice_requests_seen;
    };
    if (state.next_change_ns == std::numeric_limits<std::int64_t>::max() && !failing_) {
      wake_.wait(lock, woken);
    } else {
      // A failing line is retried every 100 ms at least.
      const std::int64_t until =
          failing_ ? std::min(state.next_change_ns, now + 100'000'000) : state.next_change_ns;
      wake_.wait_until(lock, std::chrono::steady_clock::time_point(std::chrono::nanoseconds(until)),
                       woken);
    }
  }
  lock.unlock();
  drive(0);  // the motors never keep running after the service
}

}  // namespace stepguard
