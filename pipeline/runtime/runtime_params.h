#pragma once

namespace stepguard {

// How the stage threads are joined. A realtime pipeline prefers the newest frame: when a
// stage falls behind, older frames are dropped and counted. Offline replay as fast as
// possible instead waits for the slower stage, so that every frame is scored.
struct RuntimeParams {
  int queue_capacity = 2;  // frames waiting between two stages (the pool holds two more)
  int opencv_threads = 1;  // threads OpenCV may use inside a stage: 1 on a one-core board
  double stall_s = 2.0;    // a stage busy with one frame this long is stalled (watchdog)
};

}  // namespace stepguard
