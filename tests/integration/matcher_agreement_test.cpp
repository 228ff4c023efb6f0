// Issue 9's decision agreement: the ground-guided matcher must decide as the full-range
// OpenCV StereoBM pipeline does on the generated walks (at least 99 % of frames) and lose
// none of its danger frames.

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "walk_fixture.h"

namespace stepguard::testing {
namespace {

const std::vector<std::string>& agreement_presets() {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  // The sanitizer builds look for memory errors and races on the same paths: one walk is
  // enough for that and keeps CI's time.
  static const std::vector<std::string> presets{"stairs-down-walking"};
#else
  static const std::vector<std::string> presets{
      "flat-floor",         "curb-4cm",          "curb-12cm",          "curb-18cm",
      "stairs-down",        "angled-curb-30deg", "low-texture-stairs", "noisy-stairs",
      "flat-floor-walking", "curb-12cm-walking", "stairs-down-walking"};
#endif
  return presets;
}

TEST(MatcherAgreement, GuidedDecidesAsFullRangeStereoBm) {
  std::printf("%-20s %6s %9s %8s %13s %8s\n", "walk (320x240)", "frames", "agree", "share",
              "BM dangers", "lost");
  int frames = 0, agree = 0, bm_dangers = 0, lost = 0;
  for (const std::string& preset : agreement_presets()) {
    const auto walk = generated_walk(preset, 640, 480);
    std::map<std::int64_t, DropOffState> labels;
    for (const Label& l : read_labels(walk)) {
      labels[l.t_ns] = l.state;
    }
    Config config;
    config.rectifier.width_px = 320;
    config.rectifier.height_px = 240;
    config.matcher.engine = MatcherEngine::kOpenCvBm;
    const std::vector<HazardReport> bm = replay_walk(walk, config);
    config.matcher.engine = MatcherEngine::kGuidedBm;
    const std::vector<HazardReport> guided = replay_walk(walk, config);
    ASSERT_EQ(bm.size(), guided.size()) << preset;
    int walk_agree = 0, walk_dangers = 0, walk_lost = 0;
    for (std::size_t i = 0; i < bm.size(); ++i) {
      ASSERT_EQ(bm[i].t_ns, guided[i].t_ns);
      walk_agree += bm[i].dropoff.state == guided[i].dropoff.state ? 1 : 0;
      const auto label = labels.find(bm[i].t_ns);
      const bool danger = label != labels.end() && label->second == DropOffState::kDanger &&
                          bm[i].dropoff.state == DropOffState::kDanger;
      walk_dangers += danger ? 1 : 0;
      walk_lost += danger && guided[i].dropoff.state != DropOffState::kDanger ? 1 : 0;
    }
    const auto n = static_cast<int>(bm.size());
    std::printf("%-20s %6d %9d %8.3f %13d %8d\n", preset.c_str(), n, walk_agree,
                static_cast<double>(walk_agree) / n, walk_dangers, walk_lost);
    frames += n;
    agree += walk_agree;
    bm_dangers += walk_dangers;
    lost += walk_lost;
  }
  const double share = static_cast<double>(agree) / frames;
  std::printf("%-20s %6d %9d %8.3f %13d %8d\n", "all", frames, agree, share, bm_dangers, lost);
  EXPECT_GE(share, 0.99);
  EXPECT_EQ(lost, 0);
  EXPECT_GT(bm_dangers, 50);
}

}  // namespace
}  // namespace stepguard::testing
