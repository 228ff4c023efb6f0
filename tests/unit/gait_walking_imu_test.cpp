// The gait model on real walking: shank-mounted IMU recordings of the NCSU lower-limb
// study (Zhong et al., IEEE T-ASE 2020) and of HuGaDB (Chereshnev and Kertesz-Farkas,
// 2017), in ../shared/data/imu (see its SOURCES.txt).
//
// A shank swings once per stride, so both of its rotations run at the stride frequency:
// these runs use pitch_harmonic 1. The paper's 2:1 coupling belongs to a body-mounted rig
// and cannot be checked on leg data.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/ground/gait_model.h"
#include "support/test_paths.h"

namespace stepguard::gait_walking_imu_test {
namespace {

const std::string kImu = STEPGUARD_SHARED_DATA_DIR "/imu/";

// A motion stream: time, the sagittal rotation rate and a second axis, in deg/s.
struct RateSample {
  double t_s;
  double sagittal_dps;
  double other_dps;
};

// NCSU: *__x.csv holds acc x,y,z (m/s^2) and gyro x,y,z (rad/s), *__x_time.csv the times.
// Gyro x is the shank's swing axis (3.3 rad/s standard deviation against 1.8 and 0.7).
// The first max_s seconds are read (each session is some 900 s of walking, standing,
// stairs and grass).
std::vector<RateSample> read_ncsu(const std::string& session, double max_s) {
  std::ifstream x(kImu + "ncsu-terrain/" + session + "__x.csv");
  std::ifstream t(kImu + "ncsu-terrain/" + session + "__x_time.csv");
  std::vector<RateSample> samples;
  std::string row;
  double time = 0.0;
  while (std::getline(x, row) && (t >> time) && time < max_s) {
    std::istringstream in(row);
    double v[6];
    char comma = 0;
    in >> v[0] >> comma >> v[1] >> comma >> v[2] >> comma >> v[3] >> comma >> v[4] >> comma >> v[5];
    if (!in) {
      ADD_FAILURE() << session << ": unreadable row " << samples.size() + 1;
      break;
    }
    samples.push_back({time, v[3] * 180.0 / M_PI, v[5] * 180.0 / M_PI});
  }
  return samples;
}

// HuGaDB: 4 header lines, then 39 tab-separated columns; the right shank's gyro x, y, z
// (raw int16 at +-2000 deg/s) are columns 9 to 11; saturated readings hold the last. The swing axis
// is the one that varies most, the second axis the next. The files give no times; the paper's rate
// of about 56 Hz is assumed, which scales the frequencies read but not the errors.
std::vector<RateSample> read_hugadb(const std::string& file) {
  std::ifstream in(kImu + "hugadb/" + file);
  std::vector<RateSample> samples;
  std::vector<std::array<double, 3>> gyro;
  std::string row;
  for (int i = 0; i < 4 && std::getline(in, row); ++i) {
  }
  constexpr double kRate = 56.0, kDpsPerCount = 2000.0 / 32768.0;
  while (std::getline(in, row)) {
    std::istringstream cells(row);
    std::vector<double> v;
    for (double value = 0.0; cells >> value;) {
      v.push_back(value);
    }
    if (v.size() < 39) {
      ADD_FAILURE() << file << ": row " << samples.size() + 5 << " has " << v.size() << " columns";
      break;
    }
    samples.push_back(
        {static_cast<double>(samples.size()) / kRate, v[9] * kDpsPerCount, v[10] * kDpsPerCount});
    // A saturated reading (+-32768) says only "fast": keep the previous rate.
    std::array<double, 3> g = {v[9], v[10], v[11]};
    for (std::size_t k = 0; k < 3; ++k) {
      if (std::abs(g[k]) >= 32767.0 && !gyro.empty()) {
        g[k] = gyro.back()[k];
      }
    }
    gyro.push_back(g);
  }
  double spread[3] = {0.0, 0.0, 0.0};
  const auto count = static_cast<double>(gyro.size());
  for (std::size_t k = 0; k < 3; ++k) {
    double sum = 0.0, sum_sq = 0.0;
    for (const auto& g : gyro) {
      sum += g[k], sum_sq += g[k] * g[k];
    }
    spread[k] = sum_sq / count - (sum / count) * (sum / count);
  }
  std::size_t order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](std::size_t a, std::size_t b) { return spread[a] > spread[b]; });
  for (std::size_t i = 0; i < samples.size(); ++i) {
    samples[i].sagittal_dps = gyro[i][order[0]] * kDpsPerCount;
    samples[i].other_dps = gyro[i][order[1]] * kDpsPerCount;
  }
  return samples;
}

struct GaitFigures {
  double lock_after_onset_s = -1.0;  // median over the walking starts
  int starts = 0;
  double walking_share = 0.0;  // of the samples after the first onset
  double model_rms_deg = 0.0;  // pitch 0.25 s ahead, while the model says walking
  double hold_rms_deg = 0.0;   // holding the last value, on the same samples
  double stride_hz = 0.0;      // median stride frequency while walking
};

// Integrates the rates into angles (a leaky integrator of 1 s removes the gyro's drift),
// feeds them to the model and scores its prediction 0.25 s ahead against holding the last
// value. A walking start is where the sagittal rate's standard deviation over 2 s (more
// than a stride) rises through 60 deg/s after 2 s below it.
GaitFigures run(const std::vector<RateSample>& samples) {
  GaitParams params;
  params.pitch_harmonic = 1;
  GaitModel model(params);
  const std::size_t n = samples.size();
  std::vector<double> pitch(n), roll(n);
  double p = 0.0, r = 0.0;
  for (std::size_t i = 1; i < n; ++i) {
    const double dt = samples[i].t_s - samples[i - 1].t_s;
    const double leak = std::exp(-dt / 1.0);
    p = leak * p + samples[i].sagittal_dps * dt;
    r = leak * r + samples[i].other_dps * dt;
    pitch[i] = p, roll[i] = r;
  }
  const auto ns = [](double t) { return static_cast<std::int64_t>(std::llround(t * 1e9)); };
  GaitFigures figures;
  std::vector<double> lock_delays, strides;
  double model_sq = 0.0, hold_sq = 0.0;
  int scored = 0, walking = 0, after_onset = 0;
  std::size_t ahead = 0, window_start = 0;
  // A recording that starts moving counts as a start: before it, the user stood.
  double sum = 0.0, sum_sq = 0.0, quiet_since = -2.0, onset = -1.0;
  bool moving = false;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = samples[i].t_s;
    // The 2 s spread of the sagittal rate.
    sum += samples[i].sagittal_dps, sum_sq += samples[i].sagittal_dps * samples[i].sagittal_dps;
    while (samples[window_start].t_s < t - 2.0) {
      sum -= samples[window_start].sagittal_dps;
      sum_sq -= samples[window_start].sagittal_dps * samples[window_start].sagittal_dps;
      ++window_start;
    }
    const double count = static_cast<double>(i - window_start + 1);
    const double spread = std::sqrt(std::max(0.0, sum_sq / count - (sum / count) * (sum / count)));
    if (!moving && spread > 60.0) {
      moving = true;
      if (t - quiet_since >= 2.0) {
        onset = t;
      }
    } else if (moving && spread < 60.0) {
      moving = false;
      quiet_since = t;
    }
    model.add(ns(t), {pitch[i], roll[i]});
    const bool is_walking = model.state() == GaitState::kWalking;
    if (onset >= 0.0 && is_walking) {
      lock_delays.push_back(t - onset);
      onset = -1.0;
    }
    if (!lock_delays.empty() || onset >= 0.0) {
      ++after_onset;
      walking += is_walking;
    }
    while (ahead < n && samples[ahead].t_s < t + 0.25) {
      ++ahead;
    }
    if (is_walking && ahead < n) {
      const auto predicted = model.predict(ns(samples[ahead].t_s));
      model_sq += std::pow(predicted->pitch_deg - pitch[ahead], 2);
      hold_sq += std::pow(pitch[i] - pitch[ahead], 2);
      ++scored;
      strides.push_back(model.rhythm().roll_frequency_hz);
    }
  }
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v.empty() ? -1.0 : v[v.size() / 2];
  };
  figures.starts = static_cast<int>(lock_delays.size());
  figures.lock_after_onset_s = median(lock_delays);
  figures.walking_share = after_onset ? static_cast<double>(walking) / after_onset : 0.0;
  figures.model_rms_deg = scored ? std::sqrt(model_sq / scored) : 0.0;
  figures.hold_rms_deg = scored ? std::sqrt(hold_sq / scored) : 0.0;
  figures.stride_hz = median(strides);
  return figures;
}

void check(const std::string& name, const std::vector<RateSample>& samples) {
  ASSERT_GT(samples.size(), 1000u) << name;
  const GaitFigures f = run(samples);
  std::printf(
      "%-28s %5.0f s  starts %2d  lock %4.1f s  walking %3.0f %%  stride %.2f Hz  "
      "0.25 s ahead: model %5.1f deg, hold %5.1f deg RMS\n",
      name.c_str(), samples.back().t_s, f.starts, f.lock_after_onset_s, 100.0 * f.walking_share,
      f.stride_hz, f.model_rms_deg, f.hold_rms_deg);
  EXPECT_GE(f.starts, 1) << name;
  EXPECT_GE(f.lock_after_onset_s, 0.0) << name;
  EXPECT_LT(f.lock_after_onset_s, 4.0) << name << ": more than a few strides to lock";
  EXPECT_GT(f.walking_share, 0.5) << name;
  EXPECT_LT(f.model_rms_deg, 0.6 * f.hold_rms_deg) << name;
}

TEST(GaitOnRealWalks, NcsuShankLocksAndBeatsHoldingTheLastValue) {
  for (const char* session : {"subject_001_01", "subject_004_01", "subject_005_02"}) {
    check(std::string("ncsu ") + session, read_ncsu(session, 300.0));
  }
}

TEST(GaitOnRealWalks, HugadbShankLocksAndBeatsHoldingTheLastValue) {
  for (const char* file : {"HuGaDB_v1_walking_01_00.txt", "HuGaDB_v1_walking_03_01.txt",
                           "HuGaDB_v1_walking_17_02.txt"}) {
    check(std::string("hugadb ") + std::string(file).substr(18, 5), read_hugadb(file));
  }
}

}  // namespace
}  // namespace stepguard::gait_walking_imu_test
