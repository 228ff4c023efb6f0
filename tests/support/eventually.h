#pragma once

#include <chrono>
#include <thread>

namespace stepguard::testing {

// Waits until done() (polled every 2 ms), or 20 s: a slow or loaded machine takes longer,
// the outcome is the same. The deadline only catches a hang.
template <typename Done>
bool eventually(Done&& done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace stepguard::testing
