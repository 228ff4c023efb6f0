#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/ground_geometry.h"
#include "pipeline/geometry/rectified_geometry.h"
#include "pipeline/health/calibration_check_params.h"
#include "pipeline/health/calibration_health.h"
#include "pipeline/health/floor_bias.h"
#include "pipeline/health/row_alignment.h"

namespace stepguard {

// The online calibration check (issue 25): stepguard's eyes checking themselves, cheaply.
// Every frame while warming up, then one frame every interval_s, it measures how far the
// right view's rows sit from the left's (pipeline/health/row_alignment.h) and the floor's
// disparity against its plane (floor_bias.h), and over the last window_s fits the rows'
// misalignment as a shift, a rotation and a scale (row_offset_model.h). Then:
//   - a misalignment within max_correction_px is handed back as a correction, which the
//     rectifier applies to the right view's rows (StereoRectifier::set_row_correction);
//   - one beyond it, a scale whose disparity bias at the view's sides exceeds what the
//     drop-off margins tolerate (calibration_tolerance.h), or a floor bias beyond it, is
//     kNeedsCheck: the rig cannot be read honestly, and the frames are unknown.
// Samples are kept as the calibration's own misalignment (measured plus the correction in
// force when measured), so that correcting does not change what is measured.
//
// Pure: plain images and numbers in, the health out. Buffers are sized at construction.
class CalibrationMonitor {
 public:
  // geometry: the working resolution's; camera_size: the calibration's image size;
  // tolerance_px: disparity_tolerance_px() at the working resolution.
  CalibrationMonitor(const CalibrationCheckParams& params, const RowAlignmentParams& alignment,
                     const RectifiedGeometry& geometry, cv::Size camera_size, double tolerance_px);

  // Whether the frame at t_ns is to be checked.
  bool due(std::int64_t t_ns) const;

  // Checks one frame: its rectified views at the working resolution (as corrected by
  // `applied`), its disparity and the floor plane it was matched against (nullptr when
  // none is tracked). Returns the health.
  const CalibrationHealth& check(std::int64_t t_ns, const cv::Mat& left, const cv::Mat& right,
                                 const cv::Mat& disparity16, const cv::Rect& roi, int min_d16,
                                 const DisparityPlane* floor, const RowOffsetModel& applied);

  const CalibrationHealth& health() const { return health_; }

 private:
  struct Sample {
    std::int64_t t_ns;
    double du_px, dv_px, dy_px;  // camera px about the principal point
  };
  void fit(std::int64_t t_ns);
  void decide();

  CalibrationCheckParams params_;
  RectifiedGeometry geometry_;
  cv::Size camera_size_;
  double sx_, sy_;  // working px per camera px
  double cx_, cy_;  // the principal point in camera px
  RowAlignment alignment_;
  FloorBiasMeter floor_meter_;
  std::vector<Sample> ring_;
  std::size_t head_ = 0, size_ = 0;
  std::vector<double> weights_, residuals_;  // per window sample, for the fit
  std::array<double, FloorBiasColumns::kColumns> floor_mean_px_{};
  std::array<int, FloorBiasColumns::kColumns> floor_looks_{};
  std::int64_t last_check_ns_ = 0;
  int blind_looks_ = 0;  // looks in a row whose textured points hardly matched
  CalibrationHealth health_;
};

}  // namespace stepguard
