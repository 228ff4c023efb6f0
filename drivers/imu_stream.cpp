#include "drivers/imu_stream.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "drivers/device_error.h"

namespace stepguard {

ImuStream::ImuStream(const ImuParams& params, EventCallback on_event, const IioRoots& roots)
    : params_(params), on_event_(std::move(on_event)), roots_(roots) {
  try {
    imu_ = std::make_unique<IioImu>(params_, roots_);
  } catch (const DeviceError& e) {
    if (!e.lost()) {
      throw;
    }
    ++losses_;
    if (on_event_) {
      on_event_(true, e.what());  // missing at startup: a loss like any other
    }
  }
  thread_ = std::thread([this] { run(); });
}

ImuStream::~ImuStream() {
  stop_.store(true);
  thread_.join();
}

void ImuStream::run() {
  using Clock = std::chrono::steady_clock;
  bool lost = imu_ == nullptr;
  double backoff_s = 0.1;
  auto next_attempt = Clock::now() + std::chrono::duration<double>(backoff_s);
  auto last_sample = Clock::now();
  const auto lose = [&](const std::string& reason) {
    imu_.reset();
    if (!lost) {
      lost = true;
      ++losses_;
      if (on_event_) {
        on_event_(true, reason);
      }
    }
    next_attempt = Clock::now() + std::chrono::duration<double>(backoff_s);
    backoff_s = std::min(2.0 * backoff_s, 2.0);
  };
  ImuSample sample;
  while (!stop_.load()) {
    if (imu_ == nullptr) {
      if (Clock::now() < next_attempt) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      try {
        imu_ = std::make_unique<IioImu>(params_, roots_);
        last_sample = Clock::now();
      } catch (const DeviceError& e) {
        lose(e.what());
        continue;
      }
    }
    try {
      if (imu_->read(sample, 50)) {
        last_sample = Clock::now();
        if (lost) {
          lost = false;
          backoff_s = 0.1;
          if (on_event_) {
            on_event_(false, imu_->name() + " delivering again");
          }
        }
        if (samples_.try_enqueue(sample)) {
          ++delivered_;
        } else {
          ++dropped_;  // the consumer has fallen behind; never wait for it
        }
      } else if (Clock::now() - last_sample > std::chrono::duration<double>(params_.timeout_s)) {
        char reason[96];
        std::snprintf(reason, sizeof reason, "%s: no sample for %.2f s", imu_->name().c_str(),
                      params_.timeout_s);
        lose(reason);
      }
    } catch (const DeviceError& e) {
      lose(e.what());
    }
  }
}

}  // namespace stepguard
