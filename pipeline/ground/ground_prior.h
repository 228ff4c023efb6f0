#pragma once

#include <mutex>

#include "pipeline/geometry/mount.h"
#include "pipeline/ground/ground_estimate.h"

namespace stepguard {

// The latest ground estimate, handed from the perceive stage, which tracks the floor, to
// the match stage, which searches disparity around it (issue 9's ground-guided matching).
// The match stage runs a frame or more ahead, so it guides frame n by the floor of frame
// n - 1 or older; the search band's margins are far wider than a step's pitch in that
// time. Two threads: a mutex over three numbers, taken once per frame by each.
class GroundPrior {
 public:
  explicit GroundPrior(const Mount& mount) : mount_(mount) {}

  void publish(const GroundEstimate& estimate) {
    const std::lock_guard<std::mutex> lock(mutex_);
    mount_ = estimate.mount;
    usable_ = estimate.state != GroundState::kLost;
  }

  // False while the ground is lost: the matcher then searches the whole range.
  bool latest(Mount& mount) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    mount = mount_;
    return usable_;
  }

 private:
  mutable std::mutex mutex_;
  Mount mount_;
  bool usable_ = true;
};

}  // namespace stepguard
