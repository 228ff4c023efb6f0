// Renders the generated walks the integration tests share into their cache, once,
// before any of them runs (CTest fixture "generated_walks", tests/CMakeLists.txt).
//
// Why a step of its own: each test renders a walk it finds missing, and under ctest -j two
// tests that start on the same list (the matcher agreement and the danger recall walk the
// same presets in the same order) could each render the same walk side by side in a clean
// tree. Here each walk is rendered once, and as many at a time as there are cores, because
// writing a walk's images is single-threaded while its rendering is not.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "walk_fixture.h"

namespace {

// Every preset a test replays at 640x480 (tests/integration, tests/alloc). A walk left
// out is still rendered by the first test that needs it; this list only saves time.
const std::vector<std::string> kWalks{
    "flat-floor",         "curb-4cm",          "curb-12cm",           "curb-18cm",
    "stairs-down",        "angled-curb-30deg", "low-texture-stairs",  "noisy-stairs",
    "flat-floor-walking", "curb-12cm-walking", "stairs-down-walking", "demo-walk",
    "demo-walk-walking"};

}  // namespace

// stepguard_render_walks [PRESET...]: the named walks, or every one of kWalks.
int main(int argc, char** argv) {
  const std::vector<std::string> walks =
      argc > 1 ? std::vector<std::string>(argv + 1, argv + argc) : kWalks;
  const auto start = std::chrono::steady_clock::now();
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  const auto worker = [&] {
    for (std::size_t i = next++; i < walks.size() && !failed; i = next++) {
      try {
        const auto t0 = std::chrono::steady_clock::now();
        const auto dir = stepguard::testing::generated_walk(walks[i], 640, 480);
        const std::chrono::duration<double> took = std::chrono::steady_clock::now() - t0;
        std::printf("%-22s %6.1f s  %s\n", walks[i].c_str(), took.count(), dir.c_str());
      } catch (const std::exception& e) {
        std::fprintf(stderr, "render_walks: %s: %s\n", walks[i].c_str(), e.what());
        failed = true;
      }
    }
  };
  const auto workers = static_cast<unsigned>(
      std::min<std::size_t>(std::clamp(std::thread::hardware_concurrency(), 1U, 4U), walks.size()));
  std::vector<std::thread> threads;
  for (unsigned w = 0; w < workers; ++w) {
    threads.emplace_back(worker);
  }
  for (std::thread& t : threads) {
    t.join();
  }
  const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
  std::printf("%zu walks ready in %.1f s (%u at a time)\n", walks.size(), took.count(), workers);
  return failed ? 1 : 0;
}
