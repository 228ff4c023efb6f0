#include "alerts/haptic_player.h"

#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <limits>

#include "pipeline/clock.h"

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
  std::unique_lock lock(mutex_);
  while (running_) {
    if (pending_) {
      // A cue held quietly (the user stands still before it) leaves the motors off until
      // they move again; then its pattern starts afresh.
      command.cue = pending_->quiet ? Cue::kNone : pending_->cue;
      command.start_ns = monotonic_ns();
      cue_mono_ns =
          command.cue == Cue::kNone || pending_->cue == pending_->previous ? -1 : pending_mono_ns_;
      pending_.reset();
    }
    lock.unlock();
    const std::int64_t now = monotonic_ns();
    command.side = side_.load(std::memory_order_relaxed);
    command.distance_m = distance_m_.load(std::memory_order_relaxed);
    const MotorState state = motor_state(params_, range_, lines_.fitted(), command, now);
    if (state.on != driven_ || failing_) {
      drive(state.on);
    }
    // Felt once the motors run for it (they may already have been running).
    if (cue_mono_ns >= 0 && state.on != 0 && !failing_) {
      latency_.record(monotonic_ns() - cue_mono_ns);
      cue_mono_ns = -1;
    }
    lock.lock();
    const auto woken = [this] { return !running_ || pending_.has_value(); };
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
