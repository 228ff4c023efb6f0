// "No heap allocation per frame in steady state": counts every allocation the matching,
// perception and alert stages make once warmed up, alone and inside the threaded runtime.
//
// The project's own matcher (guided-bm, the default) allocates nothing: over 1,000 frames
// of the threaded runtime the count is zero. Two allocations are outside the project's
// reach and are measured rather than hidden: OpenCV 4.6's StereoBM::compute (engine
// opencv-bm) builds its per-stripe buffers (BufferBM) on every call, a fixed number of
// blocks of a fixed size that glibc recycles. Decoding PNG recordings allocates inside
// libpng; the source here hands over frames already in memory, as a camera's mmap buffers
// would.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>

#include "alerts/arbiter.h"
#include "allocation_counter.h"
#include "daemon/alert_stage.h"
#include "daemon/configured_source.h"
#include "daemon/service.h"
#include "drivers/grey_converter.h"
#include "drivers/replay_source.h"
#include "drivers/tum_rgbd_source.h"
#include "pipeline/geometry/ground_geometry.h"
#include "pipeline/runtime/clock.h"
#include "pipeline/runtime/stereo_pipeline.h"
#include "pipeline/stereo/search_bands.h"
#include "walk_fixture.h"

namespace stepguard::testing {
namespace {

constexpr int kFrames = 60;

struct Walk {
  std::vector<cv::Mat> left, right;
  StereoCalibration calibration;
};

Walk load_walk(const std::string& preset) {
  const auto dir = generated_walk(preset, 640, 480);
  Walk walk;
  SourceParams source;
  source.path = dir.string();
  walk.calibration = calibration_for(source);
  ReplaySource replay(dir.string(), RecordingParams{}, ReplayOptions{false, false, kFrames});
  StereoFrame frame;
  while (replay.read(frame)) {
    walk.left.push_back(frame.left.clone());
    walk.right.push_back(frame.right.clone());
  }
  return walk;
}

// Frames from memory, copied into the pipeline's slots, counting allocations from the
// warm-up frame to the last.
class MemorySource : public FrameSource {
 public:
  MemorySource(const Walk& walk, int warm_up, int frames)
      : walk_(walk), warm_up_(warm_up), frames_(frames) {}

  bool read(StereoFrame& frame) override {
    if (next_ == frames_) {
      counted_ = stop_counting_allocations();
      return false;
    }
    if (next_ == warm_up_) {
      start_counting_allocations();
    }
    const auto i = static_cast<std::size_t>(next_) % walk_.left.size();
    walk_.left[i].copyTo(frame.left);
    walk_.right[i].copyTo(frame.right);
    frame.index = static_cast<std::uint64_t>(next_);
    frame.t_ns = 1'000'000'000LL + next_ * 50'000'000LL;
    frame.t_mono_ns = monotonic_ns();
    ++next_;
    return true;
  }
  cv::Size frame_size() const override { return walk_.left.front().size(); }
  std::uint64_t counted() const { return counted_; }

 private:
  const Walk& walk_;
  int warm_up_, frames_, next_ = 0;
  std::uint64_t counted_ = 0;
};

// What one StereoBM::compute call allocates once warmed up, on a textured pair.
std::uint64_t stereo_bm_allocations_per_call(const RectifiedGeometry& geometry,
                                             const MatcherParams& params) {
  StereoMatcher matcher(params, geometry);
  cv::Mat left(geometry.size, CV_8UC1), right, disparity;
  cv::randu(left, 0, 255);
  right = left.clone();
  matcher.compute(left, right, disparity);
  start_counting_allocations();
  matcher.compute(left, right, disparity);
  return stop_counting_allocations();
}

TEST(SteadyState, EachStageAllocatesNothingPerFrame) {
  const Walk walk = load_walk("stairs-down");
  Config config;
  const PipelineParams params = pipeline_params(config, walk.calibration);
  for (const auto& [width, height] : {std::pair{320, 240}, std::pair{102, 76}}) {
    RectifierParams rectifier_params{width, height};
    StereoRectifier rectifier(walk.calibration, rectifier_params);
    StereoMatcher matcher(params.matcher, rectifier.geometry());
    DropOffClassifier classifier(params.dropoff, rectifier.geometry(), params.mount);
    GroundPlaneFitter fitter(params.ground_fit, rectifier.geometry(), params.mount);
    GroundTracker tracker(params.ground, params.gait, params.mount);
    Arbiter arbiter(config.arbiter);
    cv::Mat l, r, disparity;
    SearchBands bands;
    bands.set_full(matcher.range(), height);
    const cv::Rect roi = matcher.valid_roi();
    ASSERT_TRUE(matcher.guided()) << "the default engine is the guided matcher";
    const auto one_frame = [&](std::size_t i, std::uint64_t counts[5]) {
      start_counting_allocations();
      rectifier.rectify(walk.left[i], walk.right[i], l, r);
      counts[0] += stop_counting_allocations();
      start_counting_allocations();
      // As the stages do: search around the last tracked floor.
      const Mount& floor = tracker.estimate().mount;
      floor_search_bands(floor_disparity_plane(floor, rectifier.geometry()),
                         FloorBandParams{floor.camera_height_m, params.matcher.band_drop_m,
                                         params.matcher.band_rise_m},
                         matcher.range(), roi.x, roi.x + roi.width - 1, bands);
      matcher.compute(l, r, bands, disparity);
      counts[1] += stop_counting_allocations();
      start_counting_allocations();
      HazardReport report;
      report.t_ns = static_cast<std::int64_t>(i) * 50'000'000;
      const GroundFit& fit =
          fitter.fit(disparity, matcher.valid_roi(), matcher.range().min_disparity_px * 16,
                     tracker.predict(report.t_ns));
      report.ground = tracker.update(report.t_ns, fit);
      classifier.set_mount(report.ground.mount);
      counts[4] += stop_counting_allocations();
      start_counting_allocations();
      report.dropoff = classifier.classify(disparity, matcher.valid_roi(),
                                           matcher.range().min_disparity_px * 16);
      counts[2] += stop_counting_allocations();
      start_counting_allocations();
      arbiter.update(report, report.t_ns);
      counts[3] += stop_counting_allocations();
    };
    std::uint64_t warm[5] = {}, steady[5] = {};
    for (std::size_t i = 0; i < 3; ++i) {
      one_frame(i, warm);
    }
    for (std::size_t i = 3; i < walk.left.size(); ++i) {
      one_frame(i, steady);
    }
    std::printf(
        "%dx%d allocations: warm-up (3 frames) rectify %llu match %llu classify %llu "
        "arbiter %llu ground %llu; steady (%zu frames) rectify %llu match %llu classify %llu "
        "arbiter %llu ground %llu\n",
        width, height, static_cast<unsigned long long>(warm[0]),
        static_cast<unsigned long long>(warm[1]), static_cast<unsigned long long>(warm[2]),
        static_cast<unsigned long long>(warm[3]), static_cast<unsigned long long>(warm[4]),
        walk.left.size() - 3, static_cast<unsigned long long>(steady[0]),
        static_cast<unsigned long long>(steady[1]), static_cast<unsigned long long>(steady[2]),
        static_cast<unsigned long long>(steady[3]), static_cast<unsigned long long>(steady[4]));
    EXPECT_EQ(steady[0], 0U) << "rectify allocates per frame";
    EXPECT_EQ(steady[1], 0U) << "the guided matcher allocates per frame";
    EXPECT_EQ(steady[2], 0U) << "classify allocates per frame";
    EXPECT_EQ(steady[3], 0U) << "arbiter allocates per frame";
    EXPECT_EQ(steady[4], 0U) << "ground fit and tracking allocate per frame";
  }
}

// The threaded runtime over `frames` steady frames with a matcher engine: allocations
// counted from the tenth frame on.
std::uint64_t threaded_allocations(const Walk& walk, MatcherEngine engine, int frames) {
  Config config;
  config.source.realtime = false;
  config.matcher.engine = engine;
  // Faults are not under test: a slow start (a loaded machine) would raise "frames
  // stopped", and its recovery's log line allocates inside the counted frames.
  config.arbiter.fault_after_s = 30.0;
  Logger logger(LogLevel::kError);
  std::FILE* json = std::fopen("/dev/null", "w");
  EXPECT_NE(json, nullptr);
  AlertStage alerts(config.arbiter, logger, nullptr, json);
  MemorySource source(walk, 10, 10 + frames);
  StereoPipeline pipeline(source, alerts, pipeline_params(config, walk.calibration));
  pipeline.start();
  pipeline.wait();
  std::fclose(json);
  EXPECT_EQ(pipeline.stats().frames_reported, static_cast<std::uint64_t>(10 + frames));
  return source.counted();
}

TEST(SteadyState, ThreadedRuntimeAllocatesNothingPerFrame) {
  const Walk walk = load_walk("flat-floor");  // no cue changes: no log lines to format
  // Capture copies, queues, rectification, the guided matcher, ground, classification,
  // the arbiter and the JSON line: nothing, over 1,000 frames.
  constexpr int kLongRun = 1000;
  const std::uint64_t guided = threaded_allocations(walk, MatcherEngine::kGuidedBm, kLongRun);
  std::printf("threaded runtime, guided-bm: %llu allocations over %d steady frames\n",
              static_cast<unsigned long long>(guided), kLongRun);
  EXPECT_EQ(guided, 0U);
  // With OpenCV's StereoBM, everything but its own per-call buffers.
  Config config;
  config.matcher.engine = MatcherEngine::kOpenCvBm;
  const std::uint64_t bm = threaded_allocations(walk, MatcherEngine::kOpenCvBm, 3 * kFrames);
  const PipelineParams params = pipeline_params(config, walk.calibration);
  const StereoRectifier rectifier(walk.calibration, params.rectifier);
  const std::uint64_t per_call =
      stereo_bm_allocations_per_call(rectifier.geometry(), config.matcher);
  std::printf(
      "threaded runtime, opencv-bm: %llu allocations over %d steady frames (%.2f per "
      "frame; StereoBM alone makes %llu per call)\n",
      static_cast<unsigned long long>(bm), 3 * kFrames, static_cast<double>(bm) / (3 * kFrames),
      static_cast<unsigned long long>(per_call));
  EXPECT_GT(per_call, 0U);
  // Counting starts when the capture thread reads the warm-up frame; on a loaded machine
  // the match thread may then still be on frames before it (at most the queue's slots),
  // whose StereoBM calls are counted too.
  const auto in_flight = static_cast<std::uint64_t>(config.runtime.queue_capacity + 2);
  EXPECT_LE(bm, per_call * (3 * kFrames + in_flight));
}

}  // namespace
}  // namespace stepguard::testing

namespace stepguard::testing {
namespace {

// A camera's frame turned to grey views, as V4l2StereoSource does for every pair: GREY and
// YUYV, one device or side by side, allocate nothing once the views exist. (MJPEG is
// libjpeg's: it allocates its per-image work memory on every frame, so it is not here.)
TEST(SteadyState, GreyConversionOfCameraFramesAllocatesNothing) {
  for (const CameraPixelFormat format : {CameraPixelFormat::kGrey, CameraPixelFormat::kYuyv}) {
    const std::size_t bytes_per_pixel = format == CameraPixelFormat::kYuyv ? 2 : 1;
    const std::size_t stride = 640 * bytes_per_pixel + 64;
    std::vector<std::uint8_t> buffer(stride * 240, 77);
    GreyConverter one(format, {640, 240});
    GreyConverter split(format, {640, 240});
    cv::Mat whole(240, 640, CV_8UC1);
    cv::Mat left(240, 320, CV_8UC1);
    cv::Mat right(240, 320, CV_8UC1);
    one.convert(buffer, stride, whole);
    split.convert(buffer, stride, left, &right);
    start_counting_allocations();
    for (int i = 0; i < 100; ++i) {
      one.convert(buffer, stride, whole);
      split.convert(buffer, stride, left, &right);
    }
    EXPECT_EQ(stop_counting_allocations(), 0U)
        << (format == CameraPixelFormat::kYuyv ? "YUYV" : "GREY");
    EXPECT_EQ(whole.at<std::uint8_t>(100, 100), 77);
  }
}

// A depth camera's frames through the stages: converting depth to disparity, and what
// follows it, allocate nothing once the first frames have sized the buffers. (Reading the
// TUM sequence's PNGs is libpng's, as for a stereo recording.)
TEST(SteadyState, DepthCameraFramesAllocateNothingInTheStages) {
  const std::filesystem::path walk = generated_walk("stairs-down", 640, 480);
  Config config;
  config.source.type = SourceType::kTumRgbd;
  config.depth.focal_px = 1000.0;  // the preset's rig at 640x480
  config.rectifier = {160, 120};
  TumRgbdSource source(walk.string(), config.depth, config.recording,
                       ReplayOptions{false, false, 0});
  std::vector<StereoFrame> frames(12);
  for (StereoFrame& frame : frames) {
    ASSERT_TRUE(source.read(frame));
  }
  const PipelineParams p = pipeline_params(config, configured_calibration(config));
  StereoStages stages(p);
  DisparityFrame disparity;
  HazardReport report;
  for (std::size_t i = 0; i < 3; ++i) {
    stages.match(frames[i], disparity);
    stages.perceive(disparity, report);
  }
  start_counting_allocations();
  for (std::size_t i = 3; i < frames.size(); ++i) {
    stages.match(frames[i], disparity);
    stages.perceive(disparity, report);
  }
  EXPECT_EQ(stop_counting_allocations(), 0U);
  EXPECT_GT(report.valid_depth_share, 0.5);
}

}  // namespace
}  // namespace stepguard::testing
