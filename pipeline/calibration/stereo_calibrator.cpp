#include "pipeline/calibration/stereo_calibrator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <opencv2/calib3d.hpp>

namespace stepguard {

namespace {

// The distortion model's flags, which stereoCalibrate must be given again to keep the
// coefficients calibrateCamera fitted.
constexpr int kModelFlags =
    cv::CALIB_RATIONAL_MODEL | cv::CALIB_THIN_PRISM_MODEL | cv::CALIB_TILTED_MODEL;

// One solve of the rig on a set of views.
struct Solve {
  StereoCalibration calibration;
  double left_rms_px = 0.0;
  double right_rms_px = 0.0;
  double stereo_rms_px = 0.0;
  cv::Mat per_view;  // views x 2 (left, right) RMS, px
};

std::vector<double> as_vector(const cv::Mat& row) {
  cv::Mat values;
  row.reshape(1, 1).convertTo(values, CV_64F);
  return {values.begin<double>(), values.end<double>()};
}

Solve solve(std::span<const StereoViewCorners* const> views, cv::Size size,
            const StereoCalibratorParams& params) {
  const std::vector<std::vector<cv::Point3f>> object(views.size(), params.board.object_points());
  std::vector<std::vector<cv::Point2f>> left, right;
  for (const StereoViewCorners* view : views) {
    left.push_back(view->left);
    right.push_back(view->right);
  }
  Solve s;
  cv::Mat K1, D1, K2, D2, R, T, E, F;
  std::vector<cv::Mat> rvecs, tvecs;
  s.left_rms_px = cv::calibrateCamera(object, left, size, K1, D1, rvecs, tvecs, params.camera_flags,
                                      params.criteria);
  s.right_rms_px = cv::calibrateCamera(object, right, size, K2, D2, rvecs, tvecs,
                                       params.camera_flags, params.criteria);
  const int flags = (params.refine_intrinsics ? cv::CALIB_USE_INTRINSIC_GUESS | params.camera_flags
                                              : cv::CALIB_FIX_INTRINSIC) |
                    (params.camera_flags & kModelFlags);
  s.stereo_rms_px = cv::stereoCalibrate(object, left, right, K1, D1, K2, D2, size, R, T, E, F,
                                        s.per_view, flags, params.criteria);
  s.calibration.left.K = cv::Matx33d(K1);
  s.calibration.left.D = as_vector(D1);
  s.calibration.right.K = cv::Matx33d(K2);
  s.calibration.right.D = as_vector(D2);
  s.calibration.R = cv::Matx33d(R);
  s.calibration.T = cv::Vec3d(T.reshape(1, 3));
  s.calibration.image_size = size;
  return s;
}

double view_rms(const cv::Mat& per_view, int i) {
  const double l = per_view.at<double>(i, 0), r = per_view.at<double>(i, 1);
  return std::sqrt(0.5 * (l * l + r * r));
}

std::vector<cv::Point2f> rectified(const std::vector<cv::Point2f>& corners,
                                   const CameraModel& camera, const cv::Matx33d& R,
                                   const cv::Matx34d& P) {
  std::vector<cv::Point2f> out;
  cv::undistortPoints(corners, out, camera.K, camera.D, R, P);
  return out;
}

std::string px_text(double px) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f px", px);
  return text;
}

std::string factor_text(double factor) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", factor);
  return text;
}

}  // namespace

std::vector<cv::Point3f> ChessboardGeometry::object_points() const {
  std::vector<cv::Point3f> points;
  points.reserve(static_cast<std::size_t>(inner_corners.area()));
  for (int j = 0; j < inner_corners.height; ++j) {
    for (int i = 0; i < inner_corners.width; ++i) {
      points.emplace_back(static_cast<float>(i * square_m), static_cast<float>(j * square_m), 0.0F);
    }
  }
  return points;
}

StereoCalibratorResult calibrate_stereo(std::span<const StereoViewCorners> views,
                                        cv::Size image_size, const StereoCalibratorParams& params) {
  const auto corners = static_cast<std::size_t>(params.board.inner_corners.area());
  if (corners == 0 || !(params.board.square_m > 0.0)) {
    throw std::invalid_argument("the chessboard needs inner corners and a square size above 0");
  }
  for (const StereoViewCorners& view : views) {
    if (view.left.size() != corners || view.right.size() != corners) {
      throw std::invalid_argument(view.name + ": " + std::to_string(view.left.size()) +
                                  " left and " + std::to_string(view.right.size()) +
                                  " right corners, the board has " + std::to_string(corners));
    }
  }
  const auto enough = [&](std::size_t n) {
    if (n < static_cast<std::size_t>(std::max(1, params.min_views))) {
      throw std::invalid_argument(std::to_string(n) + " usable views; calibration needs at least " +
                                  std::to_string(params.min_views));
    }
  };
  enough(views.size());

  StereoCalibratorResult result;
  result.views.resize(views.size());
  std::vector<const StereoViewCorners*> used;
  for (const StereoViewCorners& view : views) {
    used.push_back(&view);
  }
  Solve s = solve(used, image_size, params);
  for (std::size_t i = 0; i < views.size(); ++i) {
    result.views[i].name = views[i].name;
    result.views[i].left_rms_px = s.per_view.at<double>(static_cast<int>(i), 0);
    result.views[i].right_rms_px = s.per_view.at<double>(static_cast<int>(i), 1);
  }

  // Outliers (a blurred view, a corner found on the wrong square) pull the whole solve;
  // one pass of rejection against the median keeps a single bad view from hiding others.
  if (params.outlier_factor > 0.0) {
    std::vector<double> rms;
    for (int i = 0; i < s.per_view.rows; ++i) {
      rms.push_back(view_rms(s.per_view, i));
    }
    std::vector<double> sorted = rms;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                     sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double limit = std::max(params.outlier_factor * median, params.outlier_min_px);
    used.clear();
    for (std::size_t i = 0; i < views.size(); ++i) {
      if (rms[i] > limit) {
        result.views[i].rejected = true;
        result.views[i].reason = "outlier: stereo RMS " + px_text(rms[i]) + " above " +
                                 px_text(limit) + " (" + factor_text(params.outlier_factor) +
                                 " x the median " + px_text(median) + ")";
      } else {
        used.push_back(&views[i]);
      }
    }
    if (used.size() < views.size()) {
      enough(used.size());
      s = solve(used, image_size, params);
      int k = 0;
      for (ViewCalibrationError& view : result.views) {
        if (!view.rejected) {
          view.left_rms_px = s.per_view.at<double>(k, 0);
          view.right_rms_px = s.per_view.at<double>(k, 1);
          ++k;
        }
      }
    }
  }

  result.calibration = s.calibration;
  result.left_rms_px = s.left_rms_px;
  result.right_rms_px = s.right_rms_px;
  result.stereo_rms_px = s.stereo_rms_px;
  result.used_views = static_cast<int>(used.size());
  result.baseline_m = cv::norm(s.calibration.T);

  // The rectification the service will apply (pipeline/stereo/stereo_rectifier.cpp), and the
  // epipolar check it must pass: a corner's two images on one rectified row.
  const StereoCalibration& c = result.calibration;
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(c.left.K, c.left.D, c.right.K, c.right.D, image_size, c.R, c.T, R1, R2, P1, P2,
                    Q, cv::CALIB_ZERO_DISPARITY, 0.0, image_size);
  result.R1 = cv::Matx33d(R1);
  result.R2 = cv::Matx33d(R2);
  result.P1 = cv::Matx34d(P1);
  result.P2 = cv::Matx34d(P2);
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const std::vector<cv::Point2f> l = rectified(views[i].left, c.left, result.R1, result.P1);
    const std::vector<cv::Point2f> r = rectified(views[i].right, c.right, result.R2, result.P2);
    ViewCalibrationError& view = result.views[i];
    double view_sum = 0.0;
    for (std::size_t k = 0; k < l.size(); ++k) {
      const double e = std::abs(double{l[k].y} - double{r[k].y});
      view_sum += e;
      view.row_max_px = std::max(view.row_max_px, e);
    }
    view.row_mean_px = view_sum / static_cast<double>(l.size());
    if (!view.rejected) {
      sum += view_sum;
      count += l.size();
      result.row_max_px = std::max(result.row_max_px, view.row_max_px);
    }
  }
  result.row_mean_px = count ? sum / static_cast<double>(count) : 0.0;
  return result;
}

}  // namespace stepguard
