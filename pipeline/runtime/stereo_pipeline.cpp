#include "pipeline/runtime/stereo_pipeline.h"

#include <pthread.h>

#include "pipeline/runtime/clock.h"

namespace stepguard {

std::string_view to_string(PipelineStage stage) {
  switch (stage) {
    case PipelineStage::kCapture:
      return "capture";
    case PipelineStage::kMatch:
      return "match";
    case PipelineStage::kPerceive:
      return "perceive";
    case PipelineStage::kAlert:
      return "alert";
  }
  return "?";
}

StereoPipeline::StereoPipeline(FrameSource& source, ReportSink& sink, const PipelineParams& params)
    : source_(source),
      sink_(sink),
      stages_(params),
      captured_(static_cast<std::size_t>(params.runtime.queue_capacity), params.drop_policy,
                [size = source.frame_size()](StereoFrame& f) {
                  f.left.create(size, CV_8UC1);
                  f.right.create(size, CV_8UC1);
                }),
      matched_(static_cast<std::size_t>(params.runtime.queue_capacity), params.drop_policy,
               [size = stages_.geometry().size](DisparityFrame& f) {
                 f.disparity16.create(size, CV_16SC1);
               }),
      reported_(static_cast<std::size_t>(params.runtime.queue_capacity), params.drop_policy,
                [](HazardReport&) {}) {}

StereoPipeline::~StereoPipeline() {
  stop();
  for (std::thread& t : threads_) {
    if (t.joinable()) {
      t.join();
    }
  }
}

void StereoPipeline::start() {
  started_ns_ = monotonic_ns();
  threads_[0] = std::thread(&StereoPipeline::run_stage, this, &StereoPipeline::capture_loop);
  threads_[1] = std::thread(&StereoPipeline::run_stage, this, &StereoPipeline::match_loop);
  threads_[2] = std::thread(&StereoPipeline::run_stage, this, &StereoPipeline::perceive_loop);
  threads_[3] = std::thread(&StereoPipeline::run_stage, this, &StereoPipeline::alert_loop);
  pthread_setname_np(threads_[0].native_handle(), "sg-capture");
  pthread_setname_np(threads_[1].native_handle(), "sg-match");
  pthread_setname_np(threads_[2].native_handle(), "sg-perceive");
  pthread_setname_np(threads_[3].native_handle(), "sg-alert");
}

void StereoPipeline::stop() {
  stop_.store(true);
  source_.cancel();
  captured_.cancel();
  matched_.cancel();
  reported_.cancel();
}

void StereoPipeline::wait() {
  for (std::thread& t : threads_) {
    if (t.joinable()) {
      t.join();
    }
  }
  stopped_ns_ = monotonic_ns();
  std::lock_guard lock(error_mutex_);
  if (error_) {
    std::rethrow_exception(error_);
  }
}

void StereoPipeline::run_stage(void (StereoPipeline::*loop)()) {
  try {
    (this->*loop)();
  } catch (...) {
    fail(std::current_exception());
  }
  finished_threads_.fetch_add(1);
}

void StereoPipeline::fail(std::exception_ptr error) {
  {
    std::lock_guard lock(error_mutex_);
    if (!error_) {
      error_ = error;
    }
  }
  stop();
}

void StereoPipeline::capture_loop() {
  // A frame that finds no free slot is read into this spare and dropped, so the source
  // keeps its pace (and a camera its buffers) while the consumer catches up.
  StereoFrame spare;
  spare.left.create(source_.frame_size(), CV_8UC1);
  spare.right.create(source_.frame_size(), CV_8UC1);
  while (!stop_.load(std::memory_order_relaxed)) {
    StereoFrame* slot = captured_.acquire();
    StereoFrame& frame = slot ? *slot : spare;
    if (!slot && captured_.policy() == DropPolicy::kLossless) {
      break;  // cancelled while waiting
    }
    if (!source_.read(frame)) {
      // The unused slot stays with this thread: only the consumer may hand slots back to
      // the free ring (it is single-producer), and no frame will need it any more.
      break;
    }
    StageHeartbeat& heartbeat = heartbeats_[static_cast<int>(PipelineStage::kCapture)];
    heartbeat.begin(monotonic_ns());
    ++frames_captured_;
    // From the moment the frame was due (paced) or started (fast) to the moment it is ready.
    capture_latency_.record(monotonic_ns() - frame.t_mono_ns);
    if (slot) {
      captured_.publish(slot);
    }
    heartbeat.end();
  }
  captured_.close();
}

void StereoPipeline::match_loop() {
  StageHeartbeat& heartbeat = heartbeats_[static_cast<int>(PipelineStage::kMatch)];
  while (StereoFrame* frame = captured_.receive()) {
    heartbeat.begin(monotonic_ns());
    DisparityFrame* out = matched_.acquire();
    if (out) {
      stages_.match(*frame, *out);
      match_latency_.record(out->match_ns);
    }
    captured_.release(frame);
    if (out) {
      matched_.publish(out);
    }
    heartbeat.end();
  }
  matched_.close();
}

void StereoPipeline::perceive_loop() {
  StageHeartbeat& heartbeat = heartbeats_[static_cast<int>(PipelineStage::kPerceive)];
  while (DisparityFrame* frame = matched_.receive()) {
    heartbeat.begin(monotonic_ns());
    HazardReport* report = reported_.acquire();
    if (report) {
      stages_.perceive(*frame, *report, /*defer_staircase=*/true);
      perceive_latency_.record(report->perceive_ns);
      reported_.publish(report);
    }
    // The staircase model after the report has gone: it never delays a drop-off warning.
    stages_.model_staircase(*frame);
    matched_.release(frame);
    heartbeat.end();
  }
  reported_.close();
}

void StereoPipeline::alert_loop() {
  StageHeartbeat& heartbeat = heartbeats_[static_cast<int>(PipelineStage::kAlert)];
  for (;;) {
    bool idle = false;
    HazardReport* report = reported_.receive(std::chrono::milliseconds(100), &idle);
    if (report == nullptr) {
      if (!idle) {
        break;
      }
      const std::int64_t now = monotonic_ns();
      heartbeat.begin(now);
      sink_.on_idle(now);
      heartbeat.end();
      continue;
    }
    heartbeat.begin(monotonic_ns());
    sink_.on_report(*report);
    heartbeat.end();
    end_to_end_latency_.record(monotonic_ns() - report->t_mono_ns);
    ++frames_reported_;
    reported_.release(report);
  }
}

std::optional<StageStall> StereoPipeline::stalled(std::int64_t now_ns,
                                                  std::int64_t limit_ns) const {
  for (int i = 0; i < 4; ++i) {
    const std::int64_t busy = heartbeats_[i].busy_ns(now_ns);
    if (busy > limit_ns) {
      return StageStall{static_cast<PipelineStage>(i), static_cast<double>(busy) * 1e-9};
    }
  }
  return std::nullopt;
}

PipelineStats StereoPipeline::stats() const {
  PipelineStats stats;
  stats.frames_captured = frames_captured_;
  stats.frames_reported = frames_reported_;
  stats.dropped_before_match = captured_.dropped();
  stats.dropped_before_perceive = matched_.dropped();
  stats.dropped_before_alert = reported_.dropped();
  stats.capture = capture_latency_.summarise();
  stats.match = match_latency_.summarise();
  stats.perceive = perceive_latency_.summarise();
  stats.end_to_end = end_to_end_latency_.summarise();
  stats.wall_s = static_cast<double>(stopped_ns_ - started_ns_) / 1e9;
  return stats;
}

}  // namespace stepguard
