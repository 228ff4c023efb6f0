#include "pipeline/stereo/stereo_rectifier.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/geometry/calibration_check.h"

namespace stepguard {

namespace {

bool already_rectified(const StereoCalibration& c) {
  const double tolerance = 1e-9;
  return cv::norm(c.left.K, c.right.K, cv::NORM_INF) < tolerance &&
         cv::norm(c.left.D, cv::NORM_INF) < tolerance &&
         cv::norm(c.right.D, cv::NORM_INF) < tolerance &&
         cv::norm(c.R, cv::Matx33d::eye(), cv::NORM_INF) < tolerance &&
         std::abs(c.T[1]) < tolerance && std::abs(c.T[2]) < tolerance &&
         std::abs(c.left.K(0, 0) - c.left.K(1, 1)) < tolerance;
}

// The working size, once the calibration is known to be sound and the size a reduction of
// the recorded one. The loaders name the file and key of a fault; this is the pipeline's own
// guard, for a calibration made in code.
cv::Size working_size(const StereoCalibration& calibration, const RectifierParams& params) {
  if (const auto fault = check_stereo_calibration(calibration)) {
    throw std::invalid_argument("stereo calibration: " + fault->what);
  }
  const cv::Size input = calibration.image_size;
  if (params.width_px > input.width || params.height_px > input.height) {
    throw std::invalid_argument("working resolution " + std::to_string(params.width_px) + "x" +
                                std::to_string(params.height_px) + " is larger than the recorded " +
                                std::to_string(input.width) + "x" + std::to_string(input.height));
  }
  return {params.width_px, params.height_px};
}

}  // namespace

StereoRectifier::StereoRectifier(const StereoCalibration& calibration,
                                 const RectifierParams& params)
    : input_size_(calibration.image_size),
      reducer_(calibration.image_size, working_size(calibration, params)) {
  cv::Matx33d K = calibration.left.K;
  cv::Matx33d rectified_from_camera = cv::Matx33d::eye();
  double baseline_m = std::abs(calibration.T[0]);
  remap_ = !already_rectified(calibration);
  if (remap_) {
    cv::Mat R1, R2, P1, P2, Q;
    cv::stereoRectify(calibration.left.K, calibration.left.D, calibration.right.K,
                      calibration.right.D, input_size_, calibration.R, calibration.T, R1, R2, P1,
                      P2, Q, cv::CALIB_ZERO_DISPARITY, 0.0, input_size_);
    cv::initUndistortRectifyMap(calibration.left.K, calibration.left.D, R1, P1, input_size_,
                                CV_16SC2, map_left_x_, map_left_y_);
    // The right map is kept in floats too: a row correction resamples it.
    cv::initUndistortRectifyMap(calibration.right.K, calibration.right.D, R2, P2, input_size_,
                                CV_32FC1, base_right_x_, base_right_y_);
    cv::convertMaps(base_right_x_, base_right_y_, map_right_x_, map_right_y_, CV_16SC2);
    remap_right_ = true;
    K = cv::Matx33d(P1(cv::Rect(0, 0, 3, 3)));
    rectified_from_camera = cv::Matx33d(R1);
    // P2(0,3) = -fx * baseline for a horizontal rig.
    baseline_m = std::abs(P2.at<double>(0, 3) / P2.at<double>(0, 0));
  }

  // A calibration that cannot give depth must fail here, loudly: a zero baseline or focal
  // length would make every height zero, and every frame a safe floor.
  if (!(K(0, 0) > 0.0 && K(1, 1) > 0.0)) {
    throw std::invalid_argument("stereo calibration: focal lengths must be positive");
  }
  if (!(baseline_m >= 0.01)) {
    throw std::invalid_argument("stereo calibration: baseline " + std::to_string(baseline_m) +
                                " m is below 1 cm; depth would be meaningless");
  }
  if (calibration.T[0] >= 0.0 || std::abs(calibration.T[0]) < 0.9 * cv::norm(calibration.T)) {
    throw std::invalid_argument(
        "stereo calibration: T = (" + std::to_string(calibration.T[0]) + ", " +
        std::to_string(calibration.T[1]) + ", " + std::to_string(calibration.T[2]) +
        ") is not a horizontal rig with the right camera on the right (T_x must be negative "
        "and dominant); are cam0 and cam1 swapped?");
  }

  // Pixel-area reduction maps pixel centres as x_out = (x_in + 0.5) * s - 0.5.
  const double sx = static_cast<double>(params.width_px) / input_size_.width;
  const double sy = static_cast<double>(params.height_px) / input_size_.height;
  geometry_.size = cv::Size(params.width_px, params.height_px);
  geometry_.fx_px = K(0, 0) * sx;
  geometry_.fy_px = K(1, 1) * sy;
  geometry_.cx_px = (K(0, 2) + 0.5) * sx - 0.5;
  geometry_.cy_px = (K(1, 2) + 0.5) * sy - 0.5;
  geometry_.baseline_m = baseline_m;
  geometry_.rectified_from_camera = rectified_from_camera;
  camera_principal_ = cv::Point2d(K(0, 2), K(1, 2));
}

void StereoRectifier::set_row_correction(const RowOffsetModel& correction) {
  correction_ = correction;
  const bool zero =
      correction.shift_px == 0.0 && correction.rotation == 0.0 && correction.scale == 0.0;
  if (zero && !remap_) {
    remap_right_ = false;  // a rectified recording, left as it came
    return;
  }
  corrected_x_.create(input_size_, CV_32FC1);
  corrected_y_.create(input_size_, CV_32FC1);
  for (int v = 0; v < input_size_.height; ++v) {
    auto* x = corrected_x_.ptr<float>(v);
    auto* y = corrected_y_.ptr<float>(v);
    const double dv = v - camera_principal_.y;
    for (int u = 0; u < input_size_.width; ++u) {
      x[u] = static_cast<float>(u);
      y[u] = static_cast<float>(v + correction.at(u - camera_principal_.x, dv));
    }
  }
  if (remap_) {
    // The calibration's map, sampled where the correction says: a map of a map.
    cv::remap(base_right_x_, sampled_x_, corrected_x_, corrected_y_, cv::INTER_LINEAR,
              cv::BORDER_REPLICATE);
    cv::remap(base_right_y_, sampled_y_, corrected_x_, corrected_y_, cv::INTER_LINEAR,
              cv::BORDER_REPLICATE);
    cv::convertMaps(sampled_x_, sampled_y_, map_right_x_, map_right_y_, CV_16SC2);
  } else {
    cv::convertMaps(corrected_x_, corrected_y_, map_right_x_, map_right_y_, CV_16SC2);
  }
  remap_right_ = true;
}

void StereoRectifier::rectify(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out,
                              cv::Mat& right_out) {
  if (left.size() != input_size_ || right.size() != input_size_ || left.type() != CV_8UC1 ||
      right.type() != CV_8UC1) {
    throw std::invalid_argument("stereo pair does not match the calibration's 8-bit " +
                                std::to_string(input_size_.width) + "x" +
                                std::to_string(input_size_.height));
  }
  const cv::Mat* l = &left;
  const cv::Mat* r = &right;
  if (remap_) {
    cv::remap(left, rectified_left_, map_left_x_, map_left_y_, cv::INTER_LINEAR);
    l = &rectified_left_;
  }
  if (remap_right_) {
    cv::remap(right, rectified_right_, map_right_x_, map_right_y_, cv::INTER_LINEAR);
    r = &rectified_right_;
  }
  if (geometry_.size == input_size_) {
    l->copyTo(left_out);
    r->copyTo(right_out);
    return;
  }
  reducer_.reduce(*l, left_out);
  reducer_.reduce(*r, right_out);
}

void StereoRectifier::reduce_left(const cv::Mat& left, cv::Mat& left_out) {
  if (left.size() != input_size_ || left.type() != CV_8UC1) {
    throw std::invalid_argument("grey view is " + std::to_string(left.cols) + "x" +
                                std::to_string(left.rows) + ", expected 8-bit " +
                                std::to_string(input_size_.width) + "x" +
                                std::to_string(input_size_.height));
  }
  if (geometry_.size == input_size_) {
    left.copyTo(left_out);
    return;
  }
  reducer_.reduce(left, left_out);
}

}  // namespace stepguard
