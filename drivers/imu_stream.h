#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include <readerwriterqueue/readerwritercircularbuffer.h>

#include "drivers/euroc_imu.h"
#include "drivers/iio_imu.h"
#include "drivers/imu_params.h"

namespace stepguard {

// A live IIO IMU read on its own thread into a bounded lock-free queue for one consumer
// (moodycamel's BlockingReaderWriterCircularBuffer, allocated once, as the frame queues;
// its ReaderWriterQueue uses fences ThreadSanitizer cannot follow): when the consumer falls behind,
// samples are dropped and counted, never waited for. A device that fails or stays silent
// for timeout_s is reported once through the event callback (lost), closed, and reopened
// with a backoff doubling from 0.1 s to 2 s until it delivers again (back). A device that
// refuses the configuration at startup (a channel it lacks) throws from the constructor.
class ImuStream {
 public:
  using EventCallback = std::function<void(bool lost, const std::string& reason)>;

  ImuStream(const ImuParams& params, EventCallback on_event, const IioRoots& roots = {});
  ~ImuStream();
  ImuStream(const ImuStream&) = delete;
  ImuStream& operator=(const ImuStream&) = delete;

  // Consumer: the oldest waiting sample, if any.
  bool pop(ImuSample& sample) { return samples_.try_dequeue(sample); }

  std::uint64_t delivered() const { return delivered_.load(); }
  std::uint64_t dropped() const { return dropped_.load(); }
  std::uint64_t losses() const { return losses_.load(); }

 private:
  static constexpr std::size_t kCapacity = 4096;  // 2 s at 2 kHz

  void run();

  ImuParams params_;
  EventCallback on_event_;
  IioRoots roots_;
  std::unique_ptr<IioImu> imu_;
  moodycamel::BlockingReaderWriterCircularBuffer<ImuSample> samples_{kCapacity};
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> delivered_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> losses_{0};
  std::thread thread_;
};

}  // namespace stepguard
