#pragma once

#include <string>
#include <vector>

#include "config/config.h"

namespace stepguard {

// What `stepguard train` searches and where it writes.
struct TrainRequest {
  std::vector<std::string> sequences;  // labelled recordings, one scene each
  std::vector<std::string> groups;     // "NAME=DIR[,DIR...]": cross-validation inside each
  std::string criterion = "accuracy";  // "accuracy" (the paper's) or "balanced"
  std::string write_path;              // overlay config with the trained thresholds
};

// Searches T_Gl, T_Gu, T_Rl, T_Rr on the scenes, reports leave-one-scene-out
// cross-validated measures (per held-out scene and mean +- standard error), then trains on
// all scenes and writes the thresholds to an overlay config that layers over the site's
// (`stepguard run -c site.yaml -c trained.yaml`). Returns the exit status.
int run_train(const Config& config, const TrainRequest& request);

}  // namespace stepguard
