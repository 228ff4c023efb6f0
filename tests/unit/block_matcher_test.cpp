#include "pipeline/stereo/block_matcher.h"
#include "support/test_paths.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/evaluation/disparity_metrics.h"
#include "pipeline/stereo/search_bands.h"
#include "pipeline/stereo/stereo_matcher.h"

#if defined(__arm__)
#include <asm/hwcap.h>
#include <sys/auxv.h>
#endif

namespace stepguard::block_matcher_test {
namespace {

struct MiddleburyPair {
  cv::Mat left, right, truth;  // truth in px, 0 = unknown
};

MiddleburyPair tsukuba() {
  const std::string dir = STEPGUARD_SHARED_DATA_DIR "/middlebury/tsukuba";
  MiddleburyPair pair;
  pair.left = cv::imread(dir + "/scene1.row3.col3.ppm", cv::IMREAD_GRAYSCALE);
  pair.right = cv::imread(dir + "/scene1.row3.col4.ppm", cv::IMREAD_GRAYSCALE);
  const cv::Mat gt8 = cv::imread(dir + "/truedisp.row3.col3.pgm", cv::IMREAD_GRAYSCALE);
  if (!gt8.empty()) {
    gt8.convertTo(pair.truth, CV_32F, 1.0 / 16.0);  // Tsukuba stores disparity x 16
  }
  return pair;
}

DisparityRange range_of(int min_d, int count, int block) {
  DisparityRange range;
  range.min_disparity_px = min_d;
  range.num_disparities = count;
  range.block_size_px = block;
  return range;
}

// Bands that change from row to row, up and down, so that the matcher's running column
// sums are both carried and started afresh.
SearchBands wandering_bands(const DisparityRange& range, int rows, unsigned seed) {
  SearchBands bands;
  bands.set_full(range, rows);
  std::mt19937 random(seed);
  std::uniform_int_distribution<int> lo_of(range.min_disparity_px, range.max_disparity_px() - 2);
  int lo = range.min_disparity_px + 2;
  int width = 6;
  for (int v = 0; v < rows; ++v) {
    if (v % 7 == 0) {
      lo = lo_of(random);
      width = 2 + static_cast<int>(random() % 12);
    } else if (v % 3 == 0) {
      lo = std::min(lo + 1, range.max_disparity_px() - 2);
    }
    const auto index = static_cast<std::size_t>(v);
    bands.lo[index] = static_cast<std::int16_t>(lo);
    bands.hi[index] = static_cast<std::int16_t>(std::min(lo + width, range.max_disparity_px()));
  }
  return bands;
}

int differing_pixels(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::compare(a, b, diff, cv::CMP_NE);
  return cv::countNonZero(diff);
}

TEST(BlockMatcher, PrefilterMatchesTheScalarReference) {
  const MiddleburyPair pair = tsukuba();
  ASSERT_FALSE(pair.left.empty());
  MatcherParams params;
  params.engine = MatcherEngine::kGuidedBm;
  params.uniqueness_ratio = 0;
  params.texture_threshold = 0;
  // With uniqueness and texture off and a band of one disparity -- no: three, the least a
  // band has -- the output still depends on every prefiltered pixel through the costs;
  // the whole-output comparison below covers the prefilter. Here: its definition.
  cv::Mat pre;
  prefilter_xsobel_reference(pair.left, 31, pre);
  int clipped = 0;
  for (int y = 1; y < pre.rows - 1; ++y) {
    for (int x = 1; x < pre.cols - 1; ++x) {
      const auto at = [&](int yy, int xx) {
        return static_cast<int>(pair.left.at<std::uint8_t>(yy, xx));
      };
      const int g = 2 * (at(y, x + 1) - at(y, x - 1)) + at(y - 1, x + 1) - at(y - 1, x - 1) +
                    at(y + 1, x + 1) - at(y + 1, x - 1);
      const int expected = std::clamp(g, -31, 31) + 31;
      ASSERT_EQ(pre.at<std::uint8_t>(y, x), expected) << "at " << x << "," << y;
      clipped += (g < -31 || g > 31) ? 1 : 0;
    }
  }
  EXPECT_EQ(pre.at<std::uint8_t>(5, 0), 31);
  EXPECT_EQ(pre.at<std::uint8_t>(5, pre.cols - 1), 31);
  EXPECT_GT(clipped, 1000);  // the clip is exercised
}

// The vectorised matcher equals the scalar reference bit for bit, with every build of its
// kernels this machine runs (128-bit SIMD, AVX2 where the CPU has it, and OpenCV's
// portable emulation that an ARM core without NEON runs): whole range and wandering bands, with and
// without the uniqueness, texture and left-right tests, at four window sizes.
TEST(BlockMatcher, EqualsTheScalarReferenceBitForBit) {
  const MiddleburyPair pair = tsukuba();
  ASSERT_FALSE(pair.left.empty());
  struct Case {
    int min_d, count, block, uniqueness, texture;
    bool wander;
    int lr = -1;
  };
  const Case cases[] = {
      {0, 32, 9, 10, 10, false},  {0, 32, 9, 15, 10, true},  {2, 16, 5, 0, 0, true},
      {0, 48, 21, 10, 200, true}, {4, 32, 7, 25, 50, false}, {0, 32, 9, 10, 10, true, 1},
      {2, 16, 5, 0, 0, false, 0},
  };
  const std::vector<const BlockKernels*> kernels = runnable_block_kernels();
  EXPECT_EQ(kernels.front(), &portable_block_kernels());
  EXPECT_EQ(&best_block_kernels(), kernels.back());
#if defined(__x86_64__)
  // This machine's SIMD is SSE2, and AVX2 where the CPU has it: both must be exercised.
  ASSERT_NE(simd_block_kernels(), nullptr);
  EXPECT_EQ(kernels.size(), __builtin_cpu_supports("avx2") ? 3U : 2U);
#elif defined(__arm__)
  // On the board, and on qemu's Cortex-A8, NEON runs wherever the CPU reports it.
  if ((getauxval(AT_HWCAP) & HWCAP_NEON) != 0) {
    ASSERT_NE(simd_block_kernels(), nullptr);
    EXPECT_STREQ(best_block_kernels().name, "NEON");
  }
#endif
  for (const Case& c : cases) {
    MatcherParams params;
    params.engine = MatcherEngine::kGuidedBm;
    params.uniqueness_ratio = c.uniqueness;
    params.texture_threshold = c.texture;
    params.lr_max_diff_px = c.lr;
    const DisparityRange range = range_of(c.min_d, c.count, c.block);
    SearchBands bands;
    bands.set_full(range, pair.left.rows);
    if (c.wander) {
      bands = wandering_bands(range, pair.left.rows, static_cast<unsigned>(c.count + c.block));
    }
    cv::Mat reference;
    block_match_reference(pair.left, pair.right, bands, params, range, reference);
    for (const BlockKernels* k : kernels) {
      BlockMatcher matcher(params, range, pair.left.size(), k);
      cv::Mat fast;
      matcher.compute(pair.left, pair.right, bands, fast);
      const int valid = cv::countNonZero(fast >= range.min_disparity_px * 16);
      SCOPED_TRACE(std::string(k->name) + " kernels, range " + std::to_string(c.min_d) + "+" +
                   std::to_string(c.count) + " block " + std::to_string(c.block) +
                   (c.wander ? " wandering" : " full"));
      EXPECT_EQ(differing_pixels(fast, reference), 0);
      EXPECT_GT(valid, fast.rows * fast.cols / 10);  // there is something to agree on
    }
  }
}

// The same matcher twice in a row gives the same answer: no state leaks between frames.
TEST(BlockMatcher, RepeatsItselfAcrossFrames) {
  const MiddleburyPair pair = tsukuba();
  ASSERT_FALSE(pair.left.empty());
  MatcherParams params;
  params.engine = MatcherEngine::kGuidedBm;
  const DisparityRange range = range_of(0, 32, 9);
  const SearchBands wander = wandering_bands(range, pair.left.rows, 3);
  SearchBands full;
  full.set_full(range, pair.left.rows);
  BlockMatcher matcher(params, range, pair.left.size());
  cv::Mat first, other, again;
  matcher.compute(pair.left, pair.right, full, first);
  matcher.compute(pair.right, pair.left, wander, other);
  matcher.compute(pair.left, pair.right, full, again);
  EXPECT_EQ(differing_pixels(first, again), 0);
}

// On Tsukuba the whole-range matcher is as good as OpenCV's StereoBM with the same window
// and rules (the figures printed are the ones for the note).
TEST(BlockMatcher, MatchesStereoBmOnTsukuba) {
  const MiddleburyPair pair = tsukuba();
  ASSERT_FALSE(pair.left.empty() || pair.truth.empty());
  MatcherParams params;
  params.engine = MatcherEngine::kGuidedBm;
  params.lr_max_diff_px = -1;  // StereoBM's default: no left-right test
  const DisparityRange range = range_of(0, 16, 9);
  SearchBands full;
  full.set_full(range, pair.left.rows);
  BlockMatcher matcher(params, range, pair.left.size());
  cv::Mat ours, theirs, checked;
  matcher.compute(pair.left, pair.right, full, ours);
  params.lr_max_diff_px = 1;
  BlockMatcher lr_matcher(params, range, pair.left.size());
  lr_matcher.compute(pair.left, pair.right, full, checked);
  const cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(16, 9);
  bm->setUniquenessRatio(params.uniqueness_ratio);
  bm->setTextureThreshold(params.texture_threshold);
  bm->setPreFilterCap(params.prefilter_cap);
  bm->setPreFilterType(cv::StereoBM::PREFILTER_XSOBEL);
  bm->compute(pair.left, pair.right, theirs);
  const DisparityScore a = score_disparity(ours, 0, pair.truth);
  const DisparityScore b = score_disparity(theirs, 0, pair.truth);
  const DisparityScore c = score_disparity(checked, 0, pair.truth);
  std::printf(
      "Tsukuba 16 disparities 9x9 (density bad1 bad2 MAE): StereoBM %.3f %.3f %.3f %.2f; "
      "guided-bm %.3f %.3f %.3f %.2f; with the left-right test %.3f %.3f %.3f %.2f\n",
      b.density, b.bad1, b.bad2, b.mean_abs_error_px, a.density, a.bad1, a.bad2,
      a.mean_abs_error_px, c.density, c.bad1, c.bad2, c.mean_abs_error_px);
  EXPECT_NEAR(a.bad2, b.bad2, 0.005);
  EXPECT_NEAR(a.mean_abs_error_px, b.mean_abs_error_px, 0.05);
  EXPECT_NEAR(a.density, b.density, 0.01);
  // The left-right test removes wrong matches (occlusions) and keeps most of the rest.
  EXPECT_LT(c.bad1, a.bad1 * 0.9);
  EXPECT_GT(c.density, a.density - 0.05);
}

// A point whose true disparity lies beyond the band has no match inside it. Its best
// in-band cost is noise, and the left-right test must turn it invalid rather than leave
// it at a wrong height inside the band; where the cost falls toward the true match, the
// point reads on the band's edge (a deeper drop stays a drop).
struct BeyondBand {
  double inside = 0.0;  // share of pixels given a wrong disparity inside the band
  double beyond = 0.0;  // share reported beyond the band's far or near edge
};

enum class Guard { kNone, kLeftRight, kCoarse };

BeyondBand match_beyond_band(double blur_sigma, int true_d, Guard guard) {
  cv::Mat right(120, 240, CV_8U);
  cv::RNG random(7);
  random.fill(right, cv::RNG::UNIFORM, 0, 255);
  if (blur_sigma > 0.0) {
    cv::GaussianBlur(right, right, cv::Size(0, 0), blur_sigma);
    cv::normalize(right, right, 0, 255, cv::NORM_MINMAX);
  }
  cv::Mat left(right.size(), CV_8U, cv::Scalar(0));
  right(cv::Rect(0, 0, right.cols - true_d, right.rows))
      .copyTo(left(cv::Rect(true_d, 0, right.cols - true_d, right.rows)));
  MatcherParams params;
  params.engine = MatcherEngine::kGuidedBm;
  params.lr_max_diff_px = guard == Guard::kNone ? -1 : 1;
  const DisparityRange range = range_of(0, 32, 9);
  SearchBands bands;
  bands.set_full(range, left.rows);
  std::fill(bands.lo.begin(), bands.lo.end(), std::int16_t{12});
  std::fill(bands.hi.begin(), bands.hi.end(), std::int16_t{20});
  cv::Mat disparity;
  cv::Rect roi;
  if (guard == Guard::kCoarse) {
    StereoMatcher matcher(params, range, left.size());
    EXPECT_TRUE(matcher.guided());
    matcher.compute(left, right, bands, disparity);
    roi = matcher.valid_roi();
  } else {
    BlockMatcher matcher(params, range, left.size());
    matcher.compute(left, right, bands, disparity);
    roi = matcher.valid_roi();
  }
  // Away from the borders, where the coarse image has no matchable columns.
  const cv::Rect inner(roi.x + 12, roi.y + 12, roi.width - 24, roi.height - 24);
  int inside = 0, beyond = 0;
  for (int y = inner.y; y < inner.y + inner.height; ++y) {
    for (int x = inner.x; x < inner.x + inner.width; ++x) {
      const int d16 = disparity.at<std::int16_t>(y, x);
      inside += d16 > 12 * 16 && d16 < 20 * 16 ? 1 : 0;
      beyond += d16 < 12 * 16 - 16 || d16 > 20 * 16 + 16 ? (d16 >= 0 ? 1 : 0) : 0;
    }
  }
  const double area = inner.area();
  return {inside / area, beyond / area};
}

// A point whose true disparity lies beyond the band (a wall above it, a stairwell below)
// has no match inside it. Left to itself the band-limited search gives it a noisy height
// inside the band; the left-right test alone does not stop that (the least of the noisy
// costs matches back as often as not); the coarse guard reports it beyond the band.
TEST(BlockMatcher, LeavesNoWrongHeightForAPointBeyondTheBand) {
  for (const int true_d : {28, 5}) {
    for (const double blur : {0.0, 2.0}) {
      const BeyondBand none = match_beyond_band(blur, true_d, Guard::kNone);
      const BeyondBand lr = match_beyond_band(blur, true_d, Guard::kLeftRight);
      const BeyondBand coarse = match_beyond_band(blur, true_d, Guard::kCoarse);
      std::printf(
          "true disparity %d, band 12..20, blur %.0f: wrong inside the band %.3f "
          "unguarded, %.3f with the left-right test, %.3f with the coarse guard "
          "(reported beyond: %.3f)\n",
          true_d, blur, none.inside, lr.inside, coarse.inside, coarse.beyond);
      EXPECT_LT(coarse.inside, 0.05);
      EXPECT_GT(coarse.beyond, 0.9);
      EXPECT_GT(none.inside, 0.1);  // the failure the guard is there for
    }
  }
}

// Coarse to fine (matcher.band_follow_drops): where the quarter-size pass sees points
// deeper than the band (a flight down), the rows' bands are lowered to them before the fine
// search, so they are matched to a fraction of a pixel, not at the guard's quarter
// precision. Points taller than the band (true disparity 28) leave it as it was.
TEST(StereoMatcher, MatchesWhatLiesBelowTheBandInFullWhereTheCoarsePassSeesIt) {
  cv::Mat right(120, 240, CV_8U);
  cv::RNG random(7);
  random.fill(right, cv::RNG::UNIFORM, 0, 255);
  const auto share_near = [&right](int true_d, bool follow, SearchBands* searched) {
    cv::Mat left(right.size(), CV_8U, cv::Scalar(0));
    right(cv::Rect(0, 0, right.cols - true_d, right.rows))
        .copyTo(left(cv::Rect(true_d, 0, right.cols - true_d, right.rows)));
    MatcherParams params;
    params.engine = MatcherEngine::kGuidedBm;
    params.band_follow_drops = follow;
    const DisparityRange range = range_of(0, 32, 9);
    SearchBands bands;
    bands.set_full(range, left.rows);
    std::fill(bands.lo.begin(), bands.lo.end(), std::int16_t{12});
    std::fill(bands.hi.begin(), bands.hi.end(), std::int16_t{20});
    StereoMatcher matcher(params, range, left.size());
    cv::Mat disparity;
    matcher.compute(left, right, bands, disparity);
    *searched = matcher.searched_bands();
    const cv::Rect roi = matcher.valid_roi();
    const cv::Rect inner(roi.x + 12, roi.y + 12, roi.width - 24, roi.height - 24);
    cv::Mat near_truth;
    cv::inRange(disparity(inner), true_d * 16 - 4, true_d * 16 + 4, near_truth);
    return static_cast<double>(cv::countNonZero(near_truth)) / inner.area();
  };
  SearchBands followed, guarded, tall;
  const double fine = share_near(5, true, &followed);
  const double coarse = share_near(5, false, &guarded);
  std::printf(
      "true disparity 5, band 12..20: within a quarter pixel %.3f followed, %.3f from "
      "the coarse guard alone; followed band of row 60 %d..%d\n",
      fine, coarse, followed.lo[60], followed.hi[60]);
  EXPECT_GT(fine, 0.9);
  EXPECT_LT(coarse, 0.5);  // what following the drop is there for
  EXPECT_LE(followed.lo[60], 5);
  EXPECT_EQ(followed.hi[60], 20);
  EXPECT_EQ(guarded.lo[60], 12);
  share_near(28, true, &tall);
  EXPECT_EQ(tall.lo[60], 12);
  EXPECT_EQ(tall.hi[60], 20);
}

TEST(BlockMatcher, FindsTheTrueDisparityInsideTheBand) {
  cv::Mat right(80, 160, CV_8U);
  cv::RNG random(11);
  random.fill(right, cv::RNG::UNIFORM, 0, 255);
  cv::Mat left(right.size(), CV_8U, cv::Scalar(0));
  right(cv::Rect(0, 0, right.cols - 20, right.rows))
      .copyTo(left(cv::Rect(20, 0, right.cols - 20, right.rows)));
  MatcherParams params;
  params.engine = MatcherEngine::kGuidedBm;
  const DisparityRange range = range_of(0, 32, 9);
  BlockMatcher matcher(params, range, left.size());
  SearchBands bands;
  bands.set_full(range, left.rows);
  std::fill(bands.lo.begin(), bands.lo.end(), std::int16_t{15});
  std::fill(bands.hi.begin(), bands.hi.end(), std::int16_t{25});
  cv::Mat disparity;
  matcher.compute(left, right, bands, disparity);
  const cv::Rect roi = matcher.valid_roi();
  // Sub-pixel refinement of a zero-cost match leans toward the cheaper neighbour: within
  // half a pixel.
  cv::Mat near_truth;
  cv::inRange(disparity(roi), 20 * 16 - 8, 20 * 16 + 8, near_truth);
  EXPECT_EQ(cv::countNonZero(near_truth), roi.area());
}

TEST(BlockMatcher, RefusesWindowsItCannotSumInSixteenBits) {
  MatcherParams params;
  params.engine = MatcherEngine::kGuidedBm;
  EXPECT_THROW(BlockMatcher(params, range_of(0, 16, 23), cv::Size(320, 240)),
               std::invalid_argument);
  EXPECT_NO_THROW(BlockMatcher(params, range_of(0, 16, 21), cv::Size(320, 240)));
}

}  // namespace
}  // namespace stepguard::block_matcher_test
