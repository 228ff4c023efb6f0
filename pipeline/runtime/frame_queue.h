#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <vector>

#include <readerwriterqueue/readerwritercircularbuffer.h>

namespace stepguard {

// What a queue does when its consumer falls behind.
enum class DropPolicy : std::uint8_t {
  kNewestWins,    // realtime: the consumer takes the newest frame; older waiting ones are dropped
  kLossless,      // offline: the producer waits for a free slot; no frame is lost
  kDropIncoming,  // recording: every queued frame is taken in order; a producer that finds
                  // no free slot (the writer has fallen behind) drops its frame, counted,
                  // and capture never waits
};

// A bounded single-producer single-consumer queue of preallocated frame slots between two
// stage threads. Slots are made once at construction and circulate between two lock-free
// SPSC ring buffers (moodycamel's BlockingReaderWriterCircularBuffer): "free" from consumer
// to producer and "ready" from producer to consumer, so steady state allocates nothing and
// frames are never copied.
//
// With kNewestWins the consumer, on receive(), takes the newest ready slot and recycles the
// older ones, counting them as dropped; a producer that finds no free slot (the consumer
// has stalled with every slot queued) drops its frame instead and counts it too.
template <typename T>
class FrameQueue {
 public:
  FrameQueue(std::size_t capacity, DropPolicy policy, const std::function<void(T&)>& init)
      : policy_(policy), slots_(capacity + 2), free_(capacity + 2), ready_(capacity + 2) {
    for (T& slot : slots_) {
      init(slot);
      free_.try_enqueue(&slot);
    }
  }

  FrameQueue(const FrameQueue&) = delete;
  FrameQueue& operator=(const FrameQueue&) = delete;

  // Producer: a slot to fill, or nullptr when none is free (newest-wins: the frame is to be
  // dropped, and is counted) or the queue was closed while waiting (lossless).
  T* acquire() {
    T* slot = nullptr;
    if (cancelled_.load(std::memory_order_acquire)) {
      return nullptr;
    }
    if (policy_ != DropPolicy::kLossless) {
      if (!free_.try_dequeue(slot)) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        return nullptr;
      }
      return slot;
    }
    while (!free_.wait_dequeue_timed(slot, kPoll)) {
      if (cancelled_.load(std::memory_order_acquire)) {
        return nullptr;
      }
    }
    return slot;
  }

  // Producer: hands a filled slot to the consumer.
  void publish(T* slot) { ready_.try_enqueue(slot); }

  // Producer: no more frames will come.
  void close() { closed_.store(true, std::memory_order_release); }

  // Either side: stop now; a producer waiting in acquire() and a consumer waiting in
  // receive() return nullptr.
  void cancel() {
    cancelled_.store(true, std::memory_order_release);
    closed_.store(true, std::memory_order_release);
  }

  // Consumer: the next frame to process (the newest with kNewestWins), waiting for it; nullptr
  // once the queue is closed and drained, or cancelled, or (when idle is given) after
  // idle_timeout without a frame, with *idle set.
  T* receive(std::chrono::nanoseconds idle_timeout = std::chrono::nanoseconds::max(),
             bool* idle = nullptr) {
    T* slot = nullptr;
    std::chrono::nanoseconds waited{0};
    if (idle != nullptr) {
      *idle = false;
    }
    for (;;) {
      if (cancelled_.load(std::memory_order_acquire)) {
        return nullptr;
      }
      // Read closed_ before trying, so a frame published before close() is never missed.
      const bool closed = closed_.load(std::memory_order_acquire);
      if (ready_.wait_dequeue_timed(slot, closed ? std::chrono::microseconds(0) : kPoll)) {
        break;
      }
      if (closed) {
        return nullptr;
      }
      waited += kPoll;
      if (idle != nullptr && waited >= idle_timeout) {
        *idle = true;
        return nullptr;
      }
    }
    if (policy_ == DropPolicy::kNewestWins) {
      T* newer = nullptr;
      while (ready_.try_dequeue(newer)) {
        free_.try_enqueue(slot);
        dropped_.fetch_add(1, std::memory_order_relaxed);
        slot = newer;
      }
    }
    return slot;
  }

  // Consumer only: gives a processed slot back to the producer. (The free ring has one
  // producer, the consumer; a producer never returns a slot itself.)
  void release(T* slot) { free_.try_enqueue(slot); }

  // Frames dropped so far by either side.
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

  DropPolicy policy() const { return policy_; }

 private:
  static constexpr std::chrono::milliseconds kPoll{20};

  DropPolicy policy_;
  std::vector<T> slots_;
  moodycamel::BlockingReaderWriterCircularBuffer<T*> free_;
  moodycamel::BlockingReaderWriterCircularBuffer<T*> ready_;
  std::atomic<bool> closed_{false};
  std::atomic<bool> cancelled_{false};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace stepguard
