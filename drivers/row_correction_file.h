#pragma once

#include <optional>
#include <string>

#include "pipeline/geometry/row_offset_model.h"
#include "pipeline/geometry/stereo_calibration.h"

namespace stepguard {

// A name for one calibration: a hash of every number in it and its image size, so that a
// row correction kept for one rig (or one recording) is never applied to another.
std::string calibration_identity(const StereoCalibration& calibration);

// The online calibration check's row correction, kept between runs (a small YAML file under
// the service's state directory, /var/lib/stepguard): the rig's drift is measured once, not
// again after every boot. Written atomically (drivers/file_io.h).
void write_row_correction(const std::string& path, const std::string& calibration_id,
                          const RowOffsetModel& correction);

// The kept correction, if the file exists, parses, and was kept for this calibration. A file
// for another calibration, or one that does not read, gives nothing, and `why` says so
// (empty when there simply is no file).
std::optional<RowOffsetModel> read_row_correction(const std::string& path,
                                                  const std::string& calibration_id,
                                                  std::string* why);

}  // namespace stepguard
