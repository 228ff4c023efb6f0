// Google Benchmark suite for the per-frame kernels (issue 9), on one thread. The input is
// a floor seen from the default mount at 320x240 (a blurred random texture shifted row by
// row by the floor's disparity), so the guided matcher's bands are the ones it searches on
// a walk. Wall-clock figures; instructions per frame come from scripts/instructions.
//
//   build/release/bench/stepguard_kernel_bench [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/geometry/ground_geometry.h"
#include "pipeline/hazards/dropoff_classifier.h"
#include "pipeline/stereo/area_reducer.h"
#include "pipeline/stereo/block_kernels.h"
#include "pipeline/stereo/block_matcher.h"
#include "pipeline/stereo/depth_to_disparity.h"
#include "pipeline/stereo/search_bands.h"
#include "pipeline/stereo/stereo_matcher.h"

namespace stepguard {
namespace {

struct Scene {
  RectifiedGeometry geometry{cv::Size(320, 240), 500.0, 500.0, 159.5, 119.5, 0.12};
  Mount mount;
  cv::Mat left, right;
  DisparityRange range;
  SearchBands bands;

  Scene() {
    right.create(geometry.size, CV_8U);
    cv::RNG random(3);
    random.fill(right, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(right, right, cv::Size(0, 0), 1.0);
    left.create(geometry.size, CV_8U);
    const DisparityPlane floor = floor_disparity_plane(mount, geometry);
    for (int y = 0; y < left.rows; ++y) {
      for (int x = 0; x < left.cols; ++x) {
        const int xr = std::max(0, x - static_cast<int>(std::lround(floor.at(x, y))));
        left.at<std::uint8_t>(y, x) = right.at<std::uint8_t>(y, xr);
      }
    }
    range = disparity_range_for(MatcherParams{}, geometry);
    bands.set_full(range, geometry.size.height);
    const StereoMatcher m(MatcherParams{}, geometry);
    floor_search_bands(floor, FloorBandParams{mount.camera_height_m, 0.3, 0.15}, range,
                       m.valid_roi().x, m.valid_roi().x + m.valid_roi().width - 1, bands);
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

void run_block_matcher(benchmark::State& state, const BlockKernels& kernels, bool guided) {
  const Scene& s = scene();
  MatcherParams params;
  params.engine = MatcherEngine::kGuidedBm;
  BlockMatcher matcher(params, s.range, s.geometry.size, &kernels);
  SearchBands full;
  full.set_full(s.range, s.geometry.size.height);
  cv::Mat disparity;
  for (auto _ : state) {
    matcher.compute(s.left, s.right, guided ? s.bands : full, disparity);
    benchmark::DoNotOptimize(disparity.data);
  }
  state.counters["searched_share"] = guided ? searched_share(s.bands, s.range) : 1.0;
}

// BM_BlockMatcherGuided/<build> is registered in main() for every build of the kernels
// this CPU runs (portable, SSE2 or NEON, AVX2).
void BM_BlockMatcherFullRangeBest(benchmark::State& state) {
  run_block_matcher(state, best_block_kernels(), false);
}

void BM_GuidedMatcherWithCoarseGuard(benchmark::State& state) {
  const Scene& s = scene();
  StereoMatcher matcher(MatcherParams{}, s.geometry);
  cv::Mat disparity;
  for (auto _ : state) {
    matcher.compute(s.left, s.right, s.bands, disparity);
    benchmark::DoNotOptimize(disparity.data);
  }
}

void run_opencv(benchmark::State& state, MatcherEngine engine) {
  const Scene& s = scene();
  MatcherParams params;
  params.engine = engine;
  StereoMatcher matcher(params, s.geometry);
  cv::Mat disparity;
  for (auto _ : state) {
    matcher.compute(s.left, s.right, disparity);
    benchmark::DoNotOptimize(disparity.data);
  }
}

void BM_OpenCvStereoBm(benchmark::State& state) {
  run_opencv(state, MatcherEngine::kOpenCvBm);
}
void BM_OpenCvStereoSgbm(benchmark::State& state) {
  run_opencv(state, MatcherEngine::kOpenCvSgbm);
}

void BM_PrefilterRow(benchmark::State& state) {
  const Scene& s = scene();
  std::vector<std::uint8_t> out(static_cast<std::size_t>(s.left.cols) + 16);
  const BlockKernels& k = best_block_kernels();
  for (auto _ : state) {
    for (int y = 1; y < s.left.rows - 1; ++y) {
      k.prefilter_row(s.left.ptr<std::uint8_t>(y - 1), s.left.ptr<std::uint8_t>(y),
                      s.left.ptr<std::uint8_t>(y + 1), s.left.cols, 31, out.data());
    }
    benchmark::DoNotOptimize(out.data());
  }
}

void BM_AreaReduce640To320(benchmark::State& state) {
  cv::Mat in(480, 640, CV_8U);
  cv::randu(in, 0, 255);
  AreaReducer reducer(in.size(), cv::Size(320, 240));
  cv::Mat out;
  for (auto _ : state) {
    reducer.reduce(in, out);
    benchmark::DoNotOptimize(out.data);
  }
}

void BM_DropOffClassify(benchmark::State& state) {
  const Scene& s = scene();
  StereoMatcher matcher(MatcherParams{}, s.geometry);
  cv::Mat disparity;
  matcher.compute(s.left, s.right, s.bands, disparity);
  DropOffClassifier classifier(DropOffParams{}, s.geometry, s.mount);
  const int min16 = matcher.range().min_disparity_px * 16;
  for (auto _ : state) {
    benchmark::DoNotOptimize(classifier.classify(disparity, matcher.valid_roi(), min16));
  }
}

// A 640x480 depth camera frame (the floor of the default mount, 5000 per metre, one
// pixel in ten without a reading) to the working resolution's disparity: the whole of a
// depth camera's matching stage.
void BM_DepthToDisparity(benchmark::State& state) {
  const cv::Size working(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const double scale = static_cast<double>(working.height) / 480.0;
  const RectifiedGeometry sensor{cv::Size(640, 480), 525.0, 525.0, 319.5, 239.5, 0.12};
  const RectifiedGeometry g{working,
                            525.0 * scale,
                            525.0 * scale,
                            (319.5 + 0.5) * scale - 0.5,
                            (239.5 + 0.5) * scale - 0.5,
                            0.12};
  const DisparityPlane floor = floor_disparity_plane(Mount{}, sensor);
  cv::Mat depth(480, 640, CV_16UC1);
  cv::RNG random(5);
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const double d = floor.at(x, y);
      depth.at<std::uint16_t>(y, x) =
          d > 0.5 && random.uniform(0, 10) != 0
              ? static_cast<std::uint16_t>(std::min(65535.0, 5000.0 * 525.0 * 0.12 / d))
              : 0;
    }
  }
  DepthToDisparity convert(depth.size(), g, 1);
  cv::Mat disparity;
  for (auto _ : state) {
    convert.convert(depth, 5000.0, disparity);
    benchmark::DoNotOptimize(disparity.data);
  }
}

BENCHMARK(BM_DepthToDisparity)->Args({320, 240})->Args({160, 120})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BlockMatcherFullRangeBest)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GuidedMatcherWithCoarseGuard)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenCvStereoBm)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenCvStereoSgbm)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PrefilterRow)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AreaReduce640To320)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DropOffClassify)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace stepguard

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  for (const stepguard::BlockKernels* kernels : stepguard::runnable_block_kernels()) {
    std::string name = std::string("BM_BlockMatcherGuided/") + kernels->name;
    std::replace(name.begin(), name.end(), ' ', '_');
    benchmark::RegisterBenchmark(name.c_str(), [kernels](benchmark::State& state) {
      stepguard::run_block_matcher(state, *kernels, true);
    })->Unit(benchmark::kMicrosecond);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
