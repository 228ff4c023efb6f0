#pragma once

#include <cstdint>
#include <string_view>

#include "pipeline/geometry/row_offset_model.h"

namespace stepguard {

// What the online calibration check concludes (pipeline/health/calibration_monitor.h).
enum class CalibrationState : std::uint8_t {
  kUnchecked,   // too few samples yet to say; after the warmup, frames are read as the
                // calibration says (a floor without texture across its rows gives none)
  kGood,        // the rows agree within what the drop-off margins tolerate
  kCorrected,   // a small misalignment, corrected in rectification
  kNeedsCheck,  // more than can be corrected or tolerated: "calibration check needed"
};

std::string_view to_string(CalibrationState state);

// The check's figures, as of its last look. Pixels are the calibration's (camera) pixels.
struct CalibrationHealth {
  CalibrationState state = CalibrationState::kUnchecked;
  RowOffsetModel measured;     // the rows' misalignment of the calibration itself
  RowOffsetModel correction;   // what rectification applies (zero unless kCorrected)
  double max_offset_px = 0.0;  // of `measured`, at the worst corner of the view
  double residual_px = 0.0;    // RMS of the samples about `measured`
  double scale_bias_px = 0.0;  // the disparity bias `measured.scale` implies at the view's side
  double floor_bias_px =
      -1.0;  // the floor's bend across the columns no plane explains; -1 unmeasured
  double tolerance_px = 0.0;  // the disparity error the drop-off margins tolerate
  int samples = 0;            // in the window
  std::uint32_t checks = 0;   // frames checked so far
  // Still among the first warmup_frames looks: until the check has a verdict, those frames
  // are not read (a calibration far out would read as drop-offs before it could be told).
  bool warming_up = true;
  // The last looks found texture but almost none of it on the right view's rows: the rows
  // are beyond the search's reach (a rig knocked by degrees). Told as kNeedsCheck.
  bool unmatched = false;
  // The rig at this working resolution cannot resolve the drop-off margin at all: the
  // margin at the warning distance moves the floor's disparity by tolerance_px, less than
  // the matcher resolves (dropoff.min_resolvable_px). Told as kNeedsCheck on every frame,
  // whatever the looks find: a missing decision is honest, a false danger is not.
  bool unresolvable = false;
  std::int64_t t_ns = 0;  // the last checked frame's time
};

}  // namespace stepguard
