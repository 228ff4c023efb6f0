// Calibration files and rectification, on OpenCV's real stereo chessboard pairs
// (../shared/data/calib/opencv-chessboard, see its SOURCES.txt).

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/calibration_io.h"
#include "drivers/recording_error.h"
#include "pipeline/stereo/stereo_rectifier.h"
#include "support/test_paths.h"

namespace stepguard::calibration_test {
namespace {

const std::string kData = STEPGUARD_SHARED_DATA_DIR "/calib/opencv-chessboard";

// The sample set's earlier calibration (rational model, 14 coefficients), as OpenCV's
// stereo_calib sample writes it: intrinsics.yml (M1, D1, M2, D2), extrinsics.yml (R, T).
StereoCalibration sample_calibration() {
  cv::FileStorage intrinsics(kData + "/intrinsics.yml", cv::FileStorage::READ);
  cv::FileStorage extrinsics(kData + "/extrinsics.yml", cv::FileStorage::READ);
  cv::Mat M1, D1, M2, D2, R, T;
  intrinsics["M1"] >> M1;
  intrinsics["D1"] >> D1;
  intrinsics["M2"] >> M2;
  intrinsics["D2"] >> D2;
  extrinsics["R"] >> R;
  extrinsics["T"] >> T;
  StereoCalibration c;
  c.left.K = cv::Matx33d(M1);
  c.right.K = cv::Matx33d(M2);
  c.left.D.assign(D1.begin<double>(), D1.end<double>());
  c.right.D.assign(D2.begin<double>(), D2.end<double>());
  c.R = cv::Matx33d(R);
  // The sample's T is in squares (squareSize 1): in metres at the 25 mm the calibrate tests
  // take, as every calibration stepguard reads must be.
  c.T = cv::Vec3d(T.reshape(1, 3)) * 0.025;
  c.image_size = cv::Size(640, 480);
  return c;
}

// Mean |row difference| of the chessboard's corners between left and right images.
double mean_row_error(const cv::Mat& left, const cv::Mat& right) {
  std::vector<cv::Point2f> l, r;
  if (!cv::findChessboardCorners(left, cv::Size(9, 6), l) ||
      !cv::findChessboardCorners(right, cv::Size(9, 6), r)) {
    return -1.0;
  }
  const cv::TermCriteria stop(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01);
  cv::cornerSubPix(left, l, cv::Size(11, 11), cv::Size(-1, -1), stop);
  cv::cornerSubPix(right, r, cv::Size(11, 11), cv::Size(-1, -1), stop);
  double sum = 0.0;
  for (std::size_t i = 0; i < l.size(); ++i) {
    sum += static_cast<double>(std::abs(l[i].y - r[i].y));
  }
  return sum / static_cast<double>(l.size());
}

TEST(Calibration, FileRoundTripKeepsEveryCoefficient) {
  const StereoCalibration c = sample_calibration();
  ASSERT_EQ(c.left.D.size(), 14U);
  const std::string path = std::filesystem::temp_directory_path() /
                           ("stepguard-calibration-" + std::to_string(::getpid()) + ".yaml");
  write_calibration_file(path, c);
  const StereoCalibration back = read_calibration_file(path);
  std::filesystem::remove(path);
  EXPECT_EQ(back.image_size, c.image_size);
  EXPECT_LT(cv::norm(back.left.K, c.left.K, cv::NORM_INF), 1e-9);
  EXPECT_EQ(back.right.D, c.right.D);
  EXPECT_LT(cv::norm(back.R, c.R, cv::NORM_INF), 1e-12);
  EXPECT_LT(cv::norm(back.T - c.T), 1e-12);
}

TEST(Calibration, MissingKeyIsNamed) {
  const std::string path = std::filesystem::temp_directory_path() /
                           ("stepguard-calibration-bad-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
  try {
    read_calibration_file(path);
    FAIL() << "expected a RecordingError";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": K1: missing"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Calibration, RectificationAlignsTheRowsOfRealPairs) {
  const StereoCalibration c = sample_calibration();
  StereoRectifier rectifier(c, RectifierParams{640, 480});
  ASSERT_TRUE(rectifier.remaps());
  // After rectification the baseline is the length of T (in the calibration's units).
  EXPECT_NEAR(rectifier.geometry().baseline_m, cv::norm(c.T), 0.01 * cv::norm(c.T));
  int boards = 0;
  double raw_sum = 0.0, rectified_sum = 0.0;
  for (const char* id : {"01", "02", "03", "04", "05", "06"}) {
    const cv::Mat left = cv::imread(kData + "/left" + id + ".jpg", cv::IMREAD_GRAYSCALE);
    const cv::Mat right = cv::imread(kData + "/right" + id + ".jpg", cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(left.empty()) << id;
    cv::Mat l, r;
    rectifier.rectify(left, right, l, r);
    const double raw = mean_row_error(left, right);
    const double rectified = mean_row_error(l, r);
    if (raw < 0.0 || rectified < 0.0) {
      continue;  // board not found in one of the views
    }
    ++boards;
    raw_sum += raw;
    rectified_sum += rectified;
  }
  ASSERT_GE(boards, 4);
  std::printf("mean row error over %d real pairs: raw %.2f px, rectified %.2f px\n", boards,
              raw_sum / boards, rectified_sum / boards);
  EXPECT_LT(rectified_sum / boards, 1.0);
  EXPECT_LT(rectified_sum, raw_sum);
}

TEST(Calibration, WorkingResolutionScalesTheCamera) {
  const StereoCalibration c = sample_calibration();
  const StereoRectifier full(c, RectifierParams{640, 480});
  const StereoRectifier half(c, RectifierParams{320, 240});
  EXPECT_NEAR(half.geometry().fx_px, full.geometry().fx_px / 2.0, 1e-9);
  EXPECT_NEAR(half.geometry().cy_px, (full.geometry().cy_px + 0.5) / 2.0 - 0.5, 1e-9);
  EXPECT_EQ(half.geometry().baseline_m, full.geometry().baseline_m);
  EXPECT_THROW(StereoRectifier(c, RectifierParams{1280, 960}), std::invalid_argument);
}

TEST(Calibration, CalibrationsThatCannotGiveDepthAreRefused) {
  StereoCalibration c;
  c.image_size = cv::Size(640, 480);
  c.left.K = c.right.K = cv::Matx33d(500, 0, 319.5, 0, 500, 239.5, 0, 0, 1);
  c.T = cv::Vec3d(-0.12, 0, 0);
  EXPECT_NO_THROW(StereoRectifier(c, RectifierParams{320, 240}));
  c.T = cv::Vec3d(0.0, 0, 0);  // no baseline: every height would be zero
  EXPECT_THROW(StereoRectifier(c, RectifierParams{320, 240}), std::invalid_argument);
  c.T = cv::Vec3d(0.12, 0, 0);  // cameras swapped
  EXPECT_THROW(StereoRectifier(c, RectifierParams{320, 240}), std::invalid_argument);
  c.T = cv::Vec3d(-0.01, 0.12, 0);  // a vertical rig
  EXPECT_THROW(StereoRectifier(c, RectifierParams{320, 240}), std::invalid_argument);
  c.T = cv::Vec3d(-0.12, 0, 0);
  c.left.K(0, 0) = 0.0;
  EXPECT_THROW(StereoRectifier(c, RectifierParams{320, 240}), std::invalid_argument);
}

TEST(Calibration, EurocSensorFilesGiveTheBaseline) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("stepguard-euroc-" + std::to_string(::getpid()));
  for (const char* cam : {"cam0", "cam1"}) {
    std::filesystem::create_directories(dir / cam);
    const bool right = std::string(cam) == "cam1";
    std::ofstream(dir / cam / "sensor.yaml")
        << "%YAML:1.0\nsensor_type: camera\nT_BS:\n  cols: 4\n  rows: 4\n  data: [1, 0, 0, "
        << (right ? "0.11" : "0") << ", 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"
        << "rate_hz: 20\nresolution: [752, 480]\ncamera_model: pinhole\n"
        << "intrinsics: [458.6, 457.3, 367.2, 248.4]\ndistortion_model: radial-tangential\n"
        << "distortion_coefficients: [-0.28, 0.07, 0.0002, 0.00002]\n";
  }
  const StereoCalibration c = read_euroc_calibration(dir.string());
  EXPECT_EQ(c.image_size, cv::Size(752, 480));
  EXPECT_NEAR(c.T[0], -0.11, 1e-12);  // X1 = X0 - b: cam1 sits +b along cam0's x
  EXPECT_DOUBLE_EQ(c.left.K(0, 2), 367.2);
  EXPECT_EQ(c.left.D.size(), 4U);
  // A broken value is named with its line.
  std::ofstream(dir / "cam1" / "sensor.yaml")
      << "sensor_type: camera\nT_BS:\n  cols: 4\n  rows: 4\n  data: [1, 0, 0, 0.11, 0, 1, 0, 0, "
         "0, 0, 1, 0, 0, 0, 0, 1]\nresolution: [752, 480]\nintrinsics: [458.6, 457.3, x, 248.4]\n"
         "distortion_coefficients: [0, 0, 0, 0]\n";
  try {
    read_euroc_calibration(dir.string());
    ADD_FAILURE() << "expected a RecordingError";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("cam1/sensor.yaml:7:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("intrinsics: 'x' is not a number"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace stepguard::calibration_test
