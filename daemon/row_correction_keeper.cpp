#include "daemon/row_correction_keeper.h"

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "drivers/row_correction_file.h"

namespace stepguard {

namespace {

constexpr double kMovedPx = 0.1;
constexpr std::int64_t kMinIntervalNs = 60'000'000'000;

std::string resolve(const std::string& configured) {
  if (!configured.empty()) {
    return configured;
  }
  // systemd passes StateDirectory= as a colon-separated list; ours names one.
  const char* state = std::getenv("STATE_DIRECTORY");
  if (state == nullptr || *state == '\0') {
    return {};
  }
  std::string folder(state);
  folder = folder.substr(0, folder.find(':'));
  return folder + "/row-correction.yaml";
}

std::string text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", value);
  return buffer;
}

}  // namespace

RowCorrectionKeeper::RowCorrectionKeeper(const std::string& configured_path,
                                         std::string calibration_id, Logger& logger)
    : path_(resolve(configured_path)),
      calibration_id_(std::move(calibration_id)),
      logger_(logger) {}

std::optional<RowOffsetModel> RowCorrectionKeeper::restore() {
  if (path_.empty()) {
    return std::nullopt;
  }
  std::string why;
  std::optional<RowOffsetModel> kept = read_row_correction(path_, calibration_id_, &why);
  if (kept) {
    kept_ = *kept;
    have_kept_ = true;
    logger_.info("row correction restored", {{"FILE", path_},
                                             {"ROW_SHIFT_PX", text(kept->shift_px)},
                                             {"ROW_ROTATION", text(kept->rotation)},
                                             {"ROW_SCALE", text(kept->scale)}});
  } else if (!why.empty()) {
    logger_.warning("row correction not restored: " + why, {{"FILE", path_}});
  }
  return kept;
}

bool RowCorrectionKeeper::moved(const CalibrationHealth& health) const {
  if (health.state != CalibrationState::kCorrected && health.state != CalibrationState::kGood) {
    return false;  // nothing measured yet, or nothing to keep: a rig to be checked
  }
  const RowOffsetModel change{health.correction.shift_px - kept_.shift_px,
                              health.correction.rotation - kept_.rotation,
                              health.correction.scale - kept_.scale};
  return change.max_abs_px(cv::Size(640, 480)) >= kMovedPx;
}

void RowCorrectionKeeper::update(const CalibrationHealth& health, std::int64_t now_mono_ns) {
  if (path_.empty() || !moved(health)) {
    return;
  }
  if (have_kept_ && now_mono_ns - kept_mono_ns_ < kMinIntervalNs) {
    return;
  }
  kept_mono_ns_ = now_mono_ns;
  keep(health.correction);
}

void RowCorrectionKeeper::flush(const CalibrationHealth& health) {
  if (!path_.empty() && moved(health)) {
    keep(health.correction);
  }
}

void RowCorrectionKeeper::keep(const RowOffsetModel& correction) {
  try {
    write_row_correction(path_, calibration_id_, correction);
    kept_ = correction;
    have_kept_ = true;
    logger_.info("row correction kept", {{"FILE", path_},
                                         {"ROW_SHIFT_PX", text(correction.shift_px)},
                                         {"ROW_ROTATION", text(correction.rotation)},
                                         {"ROW_SCALE", text(correction.scale)}});
  } catch (const std::exception& e) {
    if (!failed_) {
      failed_ = true;
      logger_.warning(std::string("row correction not kept: ") + e.what(), {{"FILE", path_}});
    }
    have_kept_ = true;  // retried no sooner than a minute later
  }
}

}  // namespace stepguard
