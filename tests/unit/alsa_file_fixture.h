#pragma once

// Cue sounds through real ALSA: an AlsaFile test writes an ALSA configuration holding a
// "file" PCM (into a raw file, over the "null" PCM) and points ALSA_CONFIG_PATH at it,
// plays, and reads the samples back.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "alerts/cue.h"

namespace stepguard::testing {

namespace fs = std::filesystem;

inline constexpr int kRate = 22050;

// Zero crossings of one channel over [from, to) frames, as a frequency.
inline double frequency_hz(const std::vector<std::int16_t>& stereo, std::size_t from,
                           std::size_t to, int channel) {
  int crossings = 0;
  for (std::size_t i = from + 1; i < to; ++i) {
    const int a = stereo[2 * (i - 1) + static_cast<std::size_t>(channel)];
    const int b = stereo[2 * i + static_cast<std::size_t>(channel)];
    crossings += (a < 0) != (b < 0);
  }
  return crossings / 2.0 / (static_cast<double>(to - from) / kRate);
}

inline double rms(const std::vector<std::int16_t>& stereo, std::size_t from, std::size_t to,
                  int channel) {
  double sum = 0.0;
  for (std::size_t i = from; i < to; ++i) {
    const double v = stereo[2 * i + static_cast<std::size_t>(channel)];
    sum += v * v;
  }
  return std::sqrt(sum / static_cast<double>(to - from));
}

// Runs of sound (frames with a sample above `floor`) separated by at least `gap` silent
// frames, as [first, end) frame ranges.
inline std::vector<std::pair<std::size_t, std::size_t>> sounds(
    const std::vector<std::int16_t>& stereo, int floor = 200, std::size_t gap = 600) {
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  const std::size_t frames = stereo.size() / 2;
  for (std::size_t i = 0; i < frames; ++i) {
    if (std::abs(stereo[2 * i]) > floor || std::abs(stereo[2 * i + 1]) > floor) {
      if (!runs.empty() && i - runs.back().second < gap) {
        runs.back().second = i + 1;
      } else {
        runs.emplace_back(i, i + 1);
      }
    }
  }
  return runs;
}

class AlsaFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("stepguard-alsa-" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    raw_ = dir_ / "played.raw";
    std::ofstream conf(dir_ / "asound.conf");
    conf << "pcm.stepguard_test {\n  type file\n  slave.pcm { type null }\n  file \""
         << raw_.string() << "\"\n  format \"raw\"\n}\n";
    conf.close();
    setenv("ALSA_CONFIG_PATH", (dir_ / "asound.conf").c_str(), 1);
  }
  void TearDown() override { unsetenv("ALSA_CONFIG_PATH"); }

  std::vector<std::int16_t> played() const {
    std::ifstream in(raw_, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::vector<std::int16_t> samples(bytes.size() / 2);
    std::memcpy(samples.data(), bytes.data(), samples.size() * 2);
    return samples;
  }

  fs::path dir_;
  fs::path raw_;
};

inline CueEvent cue(Cue c, double distance_m = -1.0, Side side = Side::kNone) {
  CueEvent e;
  e.cue = c;
  e.distance_m = distance_m;
  e.side = side;
  return e;
}

}  // namespace stepguard::testing
