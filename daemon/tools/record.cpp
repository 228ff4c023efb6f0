#include "daemon/tools/record.h"
#include "daemon/service.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <ctime>
#include <exception>
#include <memory>
#include <thread>

#include "config/imu_axes.h"
#include "daemon/configured_source.h"
#include "drivers/euroc_writer.h"
#include "drivers/imu_stream.h"
#include "pipeline/runtime/frame_queue.h"

namespace stepguard {

RecordStats record_session(const Config& config, const RecordRequest& request, Logger& logger) {
  if (is_depth_source(config.source.type)) {
    throw std::invalid_argument(
        "source.type: stepguard record writes stereo recordings (EuRoC layout); a depth "
        "camera's frames are not recorded");
  }
  const StereoCalibration calibration = configured_calibration(config);
  ConfiguredSource frames = open_configured_source(config, logger);
  FrameSource& source = *frames.source;
  if (source.frame_size() != calibration.image_size) {
    throw std::invalid_argument(frames.name + ": images are not the calibration's size");
  }
  EurocWriter writer(request.out_dir, calibration);
  const bool keep_every_pair = frames.replay != nullptr && !config.source.realtime;
  const cv::Size size = source.frame_size();
  FrameQueue<StereoFrame> queue(static_cast<std::size_t>(request.queue_frames),
                                keep_every_pair ? DropPolicy::kLossless : DropPolicy::kDropIncoming,
                                [size](StereoFrame& slot) {
                                  slot.left.create(size, CV_8UC1);
                                  slot.right.create(size, CV_8UC1);
                                });
  // A live rig's IMU goes beside its cameras (a replayed recording's own IMU stream is
  // copied at the end instead).
  std::unique_ptr<ImuStream> imu = open_configured_imu(config, frames, logger);
  if (imu) {
    writer.set_imu(parse_camera_axes(config.imu.camera_axes, nullptr).value(), config.imu.rate_hz);
  } else if (frames.replay && frames.replay->imu_axes_known()) {
    writer.set_imu(frames.replay->camera_from_imu(), 0.0);
  }
  logger.info("recording", {{"SOURCE", frames.name},
                            {"OUT", request.out_dir},
                            {"WIDTH", std::to_string(size.width)},
                            {"HEIGHT", std::to_string(size.height)},
                            {"QUEUE", std::to_string(request.queue_frames)}});

  RecordStats stats;
  std::atomic<bool> capture_done{false};
  std::exception_ptr capture_error;
  std::exception_ptr write_error;
  std::int64_t first_t_ns = -1;
  std::int64_t last_t_ns = -1;
  const auto start = std::chrono::steady_clock::now();

  std::thread capture([&] {
    try {
      StereoFrame spare;  // read into when no slot is free, then dropped
      spare.left.create(size, CV_8UC1);
      spare.right.create(size, CV_8UC1);
      while (request.max_pairs == 0 || stats.captured < request.max_pairs) {
        StereoFrame* slot = queue.acquire();
        if (slot == nullptr && keep_every_pair) {
          break;  // cancelled while waiting
        }
        StereoFrame& target = slot != nullptr ? *slot : spare;
        if (!source.read(target)) {
          // The slot stays out of circulation: only the consumer may return slots to the
          // free ring (it is single-producer), and the session is ending anyway.
          break;
        }
        ++stats.captured;
        if (slot != nullptr) {
          queue.publish(slot);
        }
      }
    } catch (...) {
      capture_error = std::current_exception();
    }
    queue.close();
    capture_done.store(true);
  });

  std::thread write([&] {
    try {
      const auto drain_imu = [&] {
        ImuSample sample;
        while (imu && imu->pop(sample)) {
          writer.write_imu(sample);
          ++stats.imu_samples;
        }
      };
      for (;;) {
        bool idle = false;
        StereoFrame* slot = queue.receive(std::chrono::milliseconds(100), &idle);
        drain_imu();
        if (slot == nullptr) {
          if (idle) {
            continue;
          }
          break;  // closed and drained, or cancelled
        }
        writer.write_pair(slot->t_ns, slot->left, slot->right);
        if (first_t_ns < 0) {
          first_t_ns = slot->t_ns;
        }
        last_t_ns = slot->t_ns;
        queue.release(slot);
      }
      drain_imu();
    } catch (...) {
      write_error = std::current_exception();
      source.cancel();  // a writer that cannot write stops the session
      queue.cancel();
    }
  });

  const timespec poll{0, 50'000'000};
  while (!capture_done.load()) {
    const int signal = wait_stop_signal(poll);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (signal == SIGINT || signal == SIGTERM ||
        (request.max_seconds > 0.0 && elapsed >= request.max_seconds)) {
      if (signal > 0) {
        logger.info("stopping on signal", {{"SIGNAL", std::to_string(signal)}});
      }
      source.cancel();  // the capture thread ends; the writer drains what is queued
      break;
    }
  }
  capture.join();
  write.join();
  if (write_error) {
    std::rethrow_exception(write_error);
  }
  if (capture_error) {
    std::rethrow_exception(capture_error);
  }
  if (frames.replay && first_t_ns >= 0) {
    for (const ImuSample& sample : frames.replay->imu().samples) {
      if (sample.t_ns >= first_t_ns && sample.t_ns <= last_t_ns) {
        writer.write_imu(sample);
        ++stats.imu_samples;
      }
    }
  }
  writer.close();
  stats.written = writer.pairs_written();
  stats.dropped = queue.dropped();
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  logger.info("recording closed", {{"OUT", request.out_dir},
                                   {"CAPTURED", std::to_string(stats.captured)},
                                   {"WRITTEN", std::to_string(stats.written)},
                                   {"DROPPED", std::to_string(stats.dropped)},
                                   {"IMU_SAMPLES", std::to_string(stats.imu_samples)},
                                   {"IMU_DROPPED", std::to_string(imu ? imu->dropped() : 0)}});
  return stats;
}

}  // namespace stepguard
