#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/ground_geometry.h"
#include "pipeline/geometry/mount.h"
#include "pipeline/geometry/rectified_geometry.h"
#include "pipeline/ground/ground_fit_params.h"

namespace stepguard {

// One point of the disparity image: column, row and disparity, in pixels.
struct DisparityPoint {
  float u = 0.0F;
  float v = 0.0F;
  float d = 0.0F;
};

// Why a frame gave no ground fit.
enum class GroundFitRefusal : std::uint8_t {
  kNone,          // a fit was found
  kTooFewPoints,  // the region holds fewer valid points than min_points
  kThinSupport,   // the best plane has fewer inliers than min_inlier_share
  kNotAFloor,     // the best plane is no floor near the mount (a wall, the level below)
};

std::string_view to_string(GroundFitRefusal refusal);

// What one frame's fit found.
struct GroundFit {
  bool found = false;
  GroundFitRefusal refusal = GroundFitRefusal::kTooFewPoints;
  DisparityPlane plane;         // d = au + bv + c, refitted on the inliers
  Mount mount;                  // the plane as the camera's pose over it
  double inlier_share = 0.0;    // inliers over the region's valid points
  double rms_residual_m = 0.0;  // of the inliers, as height
  int points = 0;               // valid points sampled in the region
  int inliers = 0;
  int samples = 0;  // RANSAC samples drawn
  // The floor right in front of the user's feet (GroundFitParams::near_floor_share of the
  // region's rows, the nearest) against the plane: how many valid points it holds, their
  // median height above the plane (positive: the floor seen there is above it, as the
  // user's floor is above a plane through the level beyond an edge), and the pose of the
  // near floor's own plane (least squares on the points of the median's level), whose tilt
  // and roll a floor continuing into the plane shares. Measured for every plane that came
  // as far as the plausibility limits.
  int near_points = 0;
  double near_offset_m = 0.0;
  bool near_floor_seen = false;  // near_floor holds a pose (the near rows span more than one)
  Mount near_floor;
  double near_tilt_sigma_deg = 0.0;  // how well the near rows fix its tilt (standard error)
  double near_roll_sigma_deg = 0.0;  // and its roll
};

// Eq. 3 solved for m: the samples of size p needed to draw one free of contamination
// epsilon with probability upsilon. For epsilon 0.75, p 3 and upsilon 0.99 it is 293,
// the paper's "around 300".
int ransac_sample_count(double contamination, int sample_size, double confidence);

// The per-frame ground fit: samples the disparity image where the floor is expected (the
// rows whose floor lies nearer than region_distance_m from the predicted mount), finds
// the plane d = au + bv + c with most support by RANSAC (eq. 3's sample count, lowered as
// the observed inlier share allows), refits it by least squares on its inliers and
// refuses it when support is thin or the plane is no floor near the configured mount.
// Buffers are sized at construction; fit() allocates nothing. Deterministic: the random
// stream is seeded once.
class GroundPlaneFitter {
 public:
  GroundPlaneFitter(const GroundFitParams& params, const RectifiedGeometry& geometry,
                    const Mount& configured);

  // disparity16 is CV_16S in 1/16 px; pixels below min_valid_disparity16 carry no depth.
  const GroundFit& fit(const cv::Mat& disparity16, const cv::Rect& roi, int min_valid_disparity16,
                       const Mount& predicted);

  // The fit on given points (the core of fit(), for tests and offline use).
  const GroundFit& fit_points(std::span<const DisparityPoint> points);

  // What fit_points() makes of one given plane, as if RANSAC had found it: its support,
  // residual, pose, plausibility and near floor, with no refit (for tests: the exact plane
  // through the level beyond an edge that passes the height check).
  const GroundFit& judge_plane(const DisparityPlane& plane, std::span<const DisparityPoint> points);

  // The points the last fit() sampled.
  std::span<const DisparityPoint> points() const { return {points_.data(), count_}; }

 private:
  int count_inliers(const DisparityPlane& plane, std::span<const DisparityPoint> points, bool mark);
  bool refit(std::span<const DisparityPoint> points, DisparityPlane& plane) const;
  // The plane's inlier share, residual, pose and plausibility into fit_ (inlier_ marked).
  void judge(const DisparityPlane& plane, std::span<const DisparityPoint> points);
  // The near floor against the plane: GroundFit::near_points, near_offset_m, near_floor.
  void measure_near_floor(const DisparityPlane& plane, std::span<const DisparityPoint> points);

  GroundFitParams params_;
  RectifiedGeometry geometry_;
  Mount configured_;
  double relative_tolerance_;  // |d - plane| <= this * plane: within inlier_tolerance_m
  std::vector<DisparityPoint> points_;
  std::vector<std::uint8_t> inlier_;
  std::vector<float> near_heights_;  // the near floor's heights above the plane (scratch)
  std::size_t count_ = 0;
  std::minstd_rand random_{20261214U};
  GroundFit fit_;
};

}  // namespace stepguard
