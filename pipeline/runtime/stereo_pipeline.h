#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>

#include "pipeline/geometry/mount.h"
#include "pipeline/geometry/stereo_calibration.h"
#include "pipeline/hazards/dropoff_classifier.h"
#include "pipeline/hazards/dropoff_params.h"
#include "pipeline/hazards/hazard_report.h"
#include "pipeline/runtime/disparity_frame.h"
#include "pipeline/runtime/frame_queue.h"
#include "pipeline/runtime/frame_source.h"
#include "pipeline/runtime/latency_recorder.h"
#include "pipeline/runtime/pipeline_params.h"
#include "pipeline/runtime/report_sink.h"
#include "pipeline/runtime/runtime_params.h"
#include "pipeline/runtime/stage_heartbeat.h"
#include "pipeline/runtime/stereo_frame.h"
#include "pipeline/runtime/stereo_stages.h"
#include "pipeline/stereo/matcher_params.h"
#include "pipeline/stereo/rectifier_params.h"
#include "pipeline/stereo/stereo_matcher.h"
#include "pipeline/stereo/stereo_rectifier.h"

namespace stepguard {

// Counters and per-stage latencies of a run; complete once the pipeline has stopped.
struct PipelineStats {
  std::uint64_t frames_captured = 0;
  std::uint64_t frames_reported = 0;
  std::uint64_t dropped_before_match = 0;
  std::uint64_t dropped_before_perceive = 0;
  std::uint64_t dropped_before_alert = 0;
  LatencySummary capture;     // the source read: decoding, for a recording (waits excluded)
  LatencySummary match;       // rectify + resize + disparity
  LatencySummary perceive;    // drop-off classification
  LatencySummary end_to_end;  // capture timestamp to the sink's return
  double wall_s = 0.0;
};

// The pipeline's four stage threads, in data-flow order.
enum class PipelineStage : std::uint8_t { kCapture, kMatch, kPerceive, kAlert };
std::string_view to_string(PipelineStage stage);

// A stage busy with one item for longer than the service allows (StereoPipeline::stalled).
struct StageStall {
  PipelineStage stage = PipelineStage::kCapture;
  double busy_s = 0.0;
};

// The stage runtime: capture -> match -> perceive -> alert, each on its own thread, joined
// by FrameQueues. It borrows the source and the sink and owns the algorithms.
//
// The board has one core, so the threads isolate latency rather than add throughput: a
// slow match never delays the alert thread's handling of the report before it.
class StereoPipeline {
 public:
  StereoPipeline(FrameSource& source, ReportSink& sink, const PipelineParams& params);
  ~StereoPipeline();

  StereoPipeline(const StereoPipeline&) = delete;
  StereoPipeline& operator=(const StereoPipeline&) = delete;

  void start();
  // Asks every stage to stop after its current frame (safe from any thread, but not from a
  // signal handler: signal handling belongs to the daemon).
  void stop();
  // Joins the threads; rethrows the first error a stage raised.
  void wait();
  // True once the source has ended or a stage has failed, and all threads are done.
  bool finished() const { return finished_threads_.load() == 4; }

  PipelineStats stats() const;

  // The first stage that has been busy with one item for longer than limit_ns at now_ns
  // (monotonic), if any: stuck in a computation or a device call, not waiting for input.
  // The capture stage counts from a pair's arrival to its hand-over, since waiting for the
  // camera is the source's to watch (its losses are faults, not stalls). Any thread.
  std::optional<StageStall> stalled(std::int64_t now_ns, std::int64_t limit_ns) const;

  const RectifiedGeometry& geometry() const { return stages_.geometry(); }
  // A row correction to start from (a kept one); before start() only.
  void set_row_correction(const RowOffsetModel& correction) {
    stages_.set_row_correction(correction);
  }
  const StereoMatcher& matcher() const { return stages_.matcher(); }
  const DropOffClassifier& classifier() const { return stages_.classifier(); }

 private:
  void capture_loop();
  void match_loop();
  void perceive_loop();
  void alert_loop();
  void run_stage(void (StereoPipeline::*loop)());
  void fail(std::exception_ptr error);

  FrameSource& source_;
  ReportSink& sink_;
  StereoStages stages_;
  FrameQueue<StereoFrame> captured_;
  FrameQueue<DisparityFrame> matched_;
  FrameQueue<HazardReport> reported_;

  std::thread threads_[4];
  StageHeartbeat heartbeats_[4];  // indexed by PipelineStage
  std::atomic<bool> stop_{false};
  std::atomic<int> finished_threads_{0};
  std::mutex error_mutex_;
  std::exception_ptr error_;

  std::uint64_t frames_captured_ = 0;  // written by the capture thread only
  std::uint64_t frames_reported_ = 0;  // written by the alert thread only
  LatencyRecorder capture_latency_;
  LatencyRecorder match_latency_;
  LatencyRecorder perceive_latency_;
  LatencyRecorder end_to_end_latency_;
  std::int64_t started_ns_ = 0;
  std::int64_t stopped_ns_ = 0;
};

}  // namespace stepguard
