#pragma once

#include <cstdint>
#include <string>

#include "config/config.h"
#include "daemon/logger.h"

namespace stepguard {

// What `stepguard record` is asked to do.
struct RecordRequest {
  std::string out_dir;          // the EuRoC-layout folder to write (created)
  std::uint64_t max_pairs = 0;  // stop after this many pairs captured; 0 = no limit
  double max_seconds = 0.0;     // stop after this long; 0 = no limit
  int queue_frames = 16;        // pairs that may wait for the writer
};

// What a recording session did.
struct RecordStats {
  std::uint64_t captured = 0;  // pairs the source delivered
  std::uint64_t written = 0;   // pairs on disk
  std::uint64_t dropped = 0;   // pairs dropped because the writer had fallen behind
  std::uint64_t imu_samples = 0;
  double seconds = 0.0;
};

// Records the source the config names (live cameras, or a recording replayed) into the
// EuRoC layout: a capture thread reads pairs into a bounded queue of preallocated slots,
// a writer thread encodes and writes them. A live or paced source never waits for the SD
// card: when the queue is full the pair is dropped and counted. A recording replayed as
// fast as possible (source.realtime: false) waits instead, so every pair is kept. Ends at
// the source's end, at the request's limits, or on SIGINT/SIGTERM (which the caller must
// have blocked: block_stop_signals), and closes cleanly: every queued pair is written and
// every file flushed. A replayed recording's IMU stream is copied for the time recorded.
RecordStats record_session(const Config& config, const RecordRequest& request, Logger& logger);

}  // namespace stepguard
