#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "daemon/logger.h"
#include "pipeline/geometry/row_offset_model.h"
#include "pipeline/health/calibration_health.h"

namespace stepguard {

// Keeps the online calibration check's row correction between runs of the service, so that a
// rig's drift measured once is in force from the first frame of the next boot. The file is
// state.row_correction_file, or $STATE_DIRECTORY/row-correction.yaml under systemd
// (StateDirectory=stepguard: /var/lib/stepguard), and is tied to the calibration it was
// measured with (drivers/row_correction_file.h). Used by the service's main thread.
class RowCorrectionKeeper {
 public:
  // configured_path: state.row_correction_file (empty: the state directory's, if any).
  RowCorrectionKeeper(const std::string& configured_path, std::string calibration_id,
                      Logger& logger);

  // The file kept, empty when there is none.
  const std::string& path() const { return path_; }
  // The kept correction, to apply before the pipeline starts (logged either way).
  std::optional<RowOffsetModel> restore();
  // About once a second: keeps a correction the check has moved by a tenth of a pixel, at
  // most once a minute (an SD card is not written every second), or at once on the first.
  void update(const CalibrationHealth& health, std::int64_t now_mono_ns);
  // At the end of a run: keeps the last correction if it moved.
  void flush(const CalibrationHealth& health);

 private:
  void keep(const RowOffsetModel& correction);
  bool moved(const CalibrationHealth& health) const;

  std::string path_;
  std::string calibration_id_;
  Logger& logger_;
  RowOffsetModel kept_;
  bool have_kept_ = false;
  std::int64_t kept_mono_ns_ = 0;
  bool failed_ = false;  // a write failed: told once
};

}  // namespace stepguard
