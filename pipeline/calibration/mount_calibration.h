#pragma once

#include <array>
#include <memory>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/mount.h"
#include "pipeline/geometry/rectified_geometry.h"
#include "pipeline/ground/ground_fit_params.h"
#include "pipeline/ground/ground_plane_fitter.h"

namespace stepguard {

// How the mount is measured from a rig standing still over a flat floor.
struct MountCalibrationParams {
  // How far a frame's floor may lie from the configured mount and still be taken for the
  // floor. The tracker's limits (ground_fit.max_*_change) guard a known mount against the
  // level beyond a curb; here the configured mount is only a first guess, so they are wide.
  double max_height_change_m = 0.5;
  double max_tilt_change_deg = 25.0;
  double max_roll_change_deg = 20.0;
  // A fit further than this many robust standard deviations (1.4826 x the median absolute
  // deviation) from the median on any axis is left out of the mean (a person walking
  // through the view, a frame of bad matching). 0: every fit is kept.
  double outlier_sigmas = 4.0;
  // The spread below which a deviation never counts as an outlier, per axis: the fits'
  // own resolution, so a nearly noise-free recording does not reject its best frames.
  double min_sigma_height_m = 0.002;
  double min_sigma_angle_deg = 0.05;
  int min_fits = 5;  // fewer fits kept: no measurement
  // A spread above these says the rig moved during the recording (a walk's pitch swings
  // several degrees): the mean is still given, with a warning.
  double steady_sd_height_m = 0.01;
  double steady_sd_angle_deg = 1.0;
};

// The mount a recording shows, with its spread over the frames.
struct MountCalibration {
  Mount mean;                      // the mean of the fits kept
  Mount stddev;                    // their sample standard deviation, per axis
  int frames = 0;                  // frames fitted
  int fits = 0;                    // frames whose fit found the floor
  int outliers = 0;                // fits left out of the mean
  int kept = 0;                    // fits in the mean
  std::array<int, 4> refusals{};   // frames without a fit, by GroundFitRefusal
  double mean_inlier_share = 0.0;  // of the fits kept
  double mean_rms_residual_m = 0.0;

  bool measured(const MountCalibrationParams& params) const { return kept >= params.min_fits; }
  bool steady(const MountCalibrationParams& params) const {
    return stddev.camera_height_m <= params.steady_sd_height_m &&
           stddev.tilt_deg <= params.steady_sd_angle_deg &&
           stddev.roll_deg <= params.steady_sd_angle_deg;
  }
};

// Averages per-frame floor fits into one mount: frames without a fit are counted by their
// refusal, outliers are left out (outlier_sigmas), and the rest give the mean and the
// standard deviation. Pure.
MountCalibration average_mount_fits(std::span<const GroundFit> fits,
                                    const MountCalibrationParams& params);

// Measures the rig's mount (height, tilt, roll over the floor) from the disparity of a
// recording made standing still on a flat floor: each frame's floor is fitted by the
// tracker's own RANSAC fit (pipeline/ground/ground_plane_fitter.h, robotic-sensing section 3.2),
// where the mean of the fits so far (at first the configured mount) expects the floor,
// and the fits are averaged by average_mount_fits().
class MountCalibrator {
 public:
  MountCalibrator(const GroundFitParams& fit, const RectifiedGeometry& geometry,
                  const Mount& configured, const MountCalibrationParams& params);

  // One frame's disparity (CV_16S, 1/16 px, as GroundPlaneFitter::fit takes it).
  const GroundFit& add(const cv::Mat& disparity16, const cv::Rect& roi, int min_valid_disparity16);

  MountCalibration result() const { return average_mount_fits(fits_, params_); }
  const MountCalibrationParams& params() const { return params_; }

 private:
  MountCalibrationParams params_;
  std::unique_ptr<GroundPlaneFitter> fitter_;
  std::vector<GroundFit> fits_;
  Mount predicted_;
  Mount sum_{0.0, 0.0, 0.0};
  int found_ = 0;
};

}  // namespace stepguard
