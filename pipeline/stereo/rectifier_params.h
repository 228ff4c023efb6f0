#pragma once

namespace stepguard {

// The working resolution the pipeline matches and classifies at. Images are rectified at
// the recorded resolution and then reduced by pixel-area averaging (the paper's
// resolution study, section 5.2), so one recording serves every working resolution.
struct RectifierParams {
  int width_px = 320;
  int height_px = 240;
};

}  // namespace stepguard
