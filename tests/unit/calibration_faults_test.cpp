// Calibrations that must never reach the pipeline: NaN or infinite numbers, a principal
// point off the image, a rotation that is none. Each is refused by the check, by the
// rectifier and by both loaders, naming the file and the key.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <opencv2/calib3d.hpp>

#include "drivers/calibration_io.h"
#include "drivers/recording_error.h"
#include "pipeline/geometry/calibration_check.h"
#include "pipeline/stereo/stereo_rectifier.h"

namespace stepguard::calibration_faults_test {
namespace {

namespace fs = std::filesystem;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

StereoCalibration sound_rig() {
  StereoCalibration c;
  c.image_size = cv::Size(640, 480);
  c.left.K = c.right.K = cv::Matx33d(500, 0, 319.5, 0, 500, 239.5, 0, 0, 1);
  c.left.D = c.right.D = {-0.1, 0.01, 0.0, 0.0, 0.0};
  c.R = cv::Matx33d::eye();
  c.T = cv::Vec3d(-0.12, 0, 0);
  return c;
}

// The part the check blames, or -1 for none.
int blamed(const StereoCalibration& c) {
  const auto fault = check_stereo_calibration(c);
  return fault ? static_cast<int>(fault->part) : -1;
}

TEST(CalibrationCheck, ASoundRigPasses) {
  EXPECT_EQ(blamed(sound_rig()), -1);
  StereoCalibration rotated = sound_rig();
  cv::Rodrigues(cv::Vec3d(0.01, -0.02, 0.005), rotated.R);
  EXPECT_EQ(blamed(rotated), -1);
}

TEST(CalibrationCheck, EveryNonFiniteNumberIsBlamedOnItsPart) {
  for (const double bad : {kNan, kInf, -kInf}) {
    for (int i : {0, 2, 4, 5}) {  // fx, cx, fy, cy
      StereoCalibration c = sound_rig();
      c.left.K.val[i] = bad;
      EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kLeftK)) << i << " " << bad;
      c = sound_rig();
      c.right.K.val[i] = bad;
      EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kRightK)) << i << " " << bad;
    }
    for (std::size_t i = 0; i < 5; ++i) {
      StereoCalibration c = sound_rig();
      c.left.D[i] = bad;
      EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kLeftD));
      c = sound_rig();
      c.right.D[i] = bad;  // once taken for "already rectified": cv::norm of NaN is 0
      EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kRightD));
    }
    for (int i = 0; i < 9; ++i) {
      StereoCalibration c = sound_rig();
      c.R.val[i] = bad;
      EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kR));
    }
    for (int i = 0; i < 3; ++i) {
      StereoCalibration c = sound_rig();
      c.T[i] = bad;
      EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kT));
    }
  }
}

TEST(CalibrationCheck, NumbersOutOfRangeAreBlamed) {
  StereoCalibration c = sound_rig();
  c.left.K(0, 2) = 700.0;  // principal point right of the image
  EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kLeftK));
  c = sound_rig();
  c.right.K(1, 2) = -1.0;
  EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kRightK));
  c = sound_rig();
  c.left.K(1, 1) = -500.0;
  EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kLeftK));
  c = sound_rig();
  c.left.K(2, 0) = 0.5;  // not a camera matrix
  EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kLeftK));
  c = sound_rig();
  c.image_size = cv::Size(0, 480);
  EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kImageSize));
  c = sound_rig();
  c.T = cv::Vec3d(-3.34, 0.05, 0.0);  // a calibration in chessboard squares, not metres
  EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kT));
  c = sound_rig();
  c.T = cv::Vec3d(-0.005, 0, 0);
  EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kT));
}

TEST(CalibrationCheck, ARotationMustBeOneToAMillionth) {
  StereoCalibration c = sound_rig();
  c.R = cv::Matx33d::eye() * 2.0;
  EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kR));
  c.R = cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 0, -1);  // a reflection: orthonormal, det -1
  const auto fault = check_stereo_calibration(c);
  ASSERT_TRUE(fault);
  EXPECT_EQ(fault->part, CalibrationPart::kR);
  EXPECT_NE(fault->what.find("reflection"), std::string::npos) << fault->what;
  c.R = cv::Matx33d::eye();
  c.R(0, 1) = 1e-5;  // rounded to five places
  EXPECT_EQ(blamed(c), static_cast<int>(CalibrationPart::kR));
  c.R(0, 1) = 1e-7;
  EXPECT_EQ(blamed(c), -1);
}

TEST(CalibrationCheck, TheRectifierRefusesWhatTheCheckRefuses) {
  StereoCalibration c = sound_rig();
  c.left.K(0, 2) = kNan;
  EXPECT_THROW(StereoRectifier(c, RectifierParams{320, 240}), std::invalid_argument);
  c = sound_rig();
  c.right.K(0, 0) = kNan;  // a NaN difference of K once read as "the same camera"
  c.right.D = c.left.D = {0, 0, 0, 0, 0};
  EXPECT_THROW(StereoRectifier(c, RectifierParams{320, 240}), std::invalid_argument);
  c = sound_rig();
  c.R = cv::Matx33d(1, 0, 0, 0, -1, 0, 0, 0, 1);
  EXPECT_THROW(StereoRectifier(c, RectifierParams{320, 240}), std::invalid_argument);
}

// A recording's two sensor.yaml files, cam0 at the origin and cam1 11 cm along x.
class EurocFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("stepguard-euroc-faults-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    write("cam0", "[458.6, 457.3, 367.2, 248.4]", "[-0.28, 0.07, 0.0002, 0.00002]",
          "[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]");
    write("cam1", "[458.6, 457.3, 367.2, 248.4]", "[-0.28, 0.07, 0.0002, 0.00002]",
          "[1, 0, 0, 0.11, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]");
  }
  void TearDown() override { fs::remove_all(dir_); }

  void write(const std::string& cam, const std::string& intrinsics, const std::string& distortion,
             const std::string& t_bs) {
    fs::create_directories(dir_ / cam);
    std::ofstream(dir_ / cam / "sensor.yaml")
        << "%YAML:1.0\nsensor_type: camera\nT_BS:\n  cols: 4\n  rows: 4\n  data: " << t_bs
        << "\nresolution: [752, 480]\ncamera_model: pinhole\nintrinsics: " << intrinsics
        << "\ndistortion_model: radial-tangential\ndistortion_coefficients: " << distortion << "\n";
  }

  // The loader's error, or "" when it loads.
  std::string error() const {
    try {
      read_euroc_calibration(dir_.string());
    } catch (const RecordingError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

TEST_F(EurocFaults, ASoundPairLoads) {
  EXPECT_EQ(error(), "");
}

TEST_F(EurocFaults, ANanPrincipalPointIsNamedByFileLineAndKey) {
  write("cam0", "[458.6, 457.3, .nan, 248.4]", "[0, 0, 0, 0]",
        "[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]");
  const std::string e = error();
  EXPECT_NE(e.find("cam0/sensor.yaml:9:"), std::string::npos) << e;
  EXPECT_NE(e.find("intrinsics: '.nan' is not a finite number"), std::string::npos) << e;
}

TEST_F(EurocFaults, InfiniteDistortionOfTheRightCameraIsNamed) {
  write("cam1", "[458.6, 457.3, 367.2, 248.4]", "[0, .inf, 0, 0]",
        "[1, 0, 0, 0.11, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]");
  const std::string e = error();
  EXPECT_NE(e.find("cam1/sensor.yaml:11:"), std::string::npos) << e;
  EXPECT_NE(e.find("distortion_coefficients: '.inf'"), std::string::npos) << e;
}

TEST_F(EurocFaults, APrincipalPointOffTheImageIsNamed) {
  write("cam1", "[458.6, 457.3, 900, 248.4]", "[0, 0, 0, 0]",
        "[1, 0, 0, 0.11, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]");
  const std::string e = error();
  EXPECT_NE(e.find("cam1/sensor.yaml:9:"), std::string::npos) << e;
  EXPECT_NE(e.find("intrinsics: cx 900 px is outside the image"), std::string::npos) << e;
}

TEST_F(EurocFaults, ATransformWhoseRotationIsNoneIsNamed) {
  write("cam1", "[458.6, 457.3, 367.2, 248.4]", "[0, 0, 0, 0]",
        "[2, 0, 0, 0.11, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1]");
  std::string e = error();
  EXPECT_NE(e.find("cam1/sensor.yaml:6:"), std::string::npos) << e;
  EXPECT_NE(e.find("T_BS: its rotation part is not a rotation"), std::string::npos) << e;
  // A reflection is a fault of the calibration, not a dark frame later on.
  write("cam1", "[458.6, 457.3, 367.2, 248.4]", "[0, 0, 0, 0]",
        "[1, 0, 0, 0.11, 0, -1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]");
  e = error();
  EXPECT_NE(e.find("T_BS: its rotation part is not a rotation: its determinant is -1"),
            std::string::npos)
      << e;
  write("cam1", "[458.6, 457.3, 367.2, 248.4]", "[0, 0, 0, 0]",
        "[1, 0, 0, .nan, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]");
  e = error();
  EXPECT_NE(e.find("cam1/sensor.yaml:6:"), std::string::npos) << e;
  EXPECT_NE(e.find("data: '.nan' is not a finite number"), std::string::npos) << e;
  write("cam1", "[458.6, 457.3, 367.2, 248.4]", "[0, 0, 0, 0]",
        "[1, 0, 0, 0.11, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1]");
  EXPECT_NE(error().find("T_BS: its last row is not 0, 0, 0, 1"), std::string::npos);
}

TEST_F(EurocFaults, TheImuPoseMustBeARotationToAMillionth) {
  fs::create_directories(dir_ / "imu0");
  std::ofstream(dir_ / "imu0" / "sensor.yaml")
      << "sensor_type: imu\nT_BS:\n  cols: 4\n  rows: 4\n"
      << "  data: [0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0, 0, 1]\n";
  EXPECT_TRUE(read_euroc_camera_from_imu(dir_.string()));
  std::ofstream(dir_ / "imu0" / "sensor.yaml")
      << "sensor_type: imu\nT_BS:\n  cols: 4\n  rows: 4\n"
      << "  data: [0, -1, 0, 0, 0, 0, -1, 0, 1.0001, 0, 0, 0, 0, 0, 0, 1]\n";
  try {
    read_euroc_camera_from_imu(dir_.string());
    ADD_FAILURE() << "expected a RecordingError";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("imu0/sensor.yaml:5:"), std::string::npos) << e.what();
  }
}

std::string matrix_text(int rows, int cols, const std::string& data) {
  return "!!opencv-matrix\n   rows: " + std::to_string(rows) +
         "\n   cols: " + std::to_string(cols) + "\n   dt: d\n   data: [ " + data + " ]";
}

// A calibration file as stepguard calibrate writes it, with one entry replaced.
std::string calibration_file_error(const std::string& key, const std::string& value) {
  const fs::path path = fs::temp_directory_path() /
                        ("stepguard-calibration-fault-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream out(path);
  out << "%YAML:1.0\n---\n";
  const auto entry = [&](const std::string& name, const std::string& matrix) {
    out << name << ": " << (name == key ? value : matrix) << "\n";
  };
  entry("image_width", "640");
  entry("image_height", "480");
  entry("K1", matrix_text(3, 3, "500., 0., 319.5, 0., 500., 239.5, 0., 0., 1."));
  entry("D1", matrix_text(1, 5, "0., 0., 0., 0., 0."));
  entry("K2", matrix_text(3, 3, "500., 0., 319.5, 0., 500., 239.5, 0., 0., 1."));
  entry("D2", matrix_text(1, 5, "0., 0., 0., 0., 0."));
  entry("R", matrix_text(3, 3, "1., 0., 0., 0., 1., 0., 0., 0., 1."));
  entry("T", matrix_text(3, 1, "-0.12, 0., 0."));
  out.close();
  std::string error;
  try {
    read_calibration_file(path.string());
  } catch (const RecordingError& e) {
    error = e.what();
  }
  fs::remove(path);
  return error;
}

TEST(CalibrationFileFaults, EachBadEntryIsNamedByKey) {
  EXPECT_EQ(calibration_file_error("", ""), "");
  const std::string k_nan_cx = matrix_text(3, 3, "500., 0., .nan, 0., 500., 239.5, 0., 0., 1.");
  EXPECT_NE(calibration_file_error("K1", k_nan_cx).find(": K1: K(0,2) is nan"), std::string::npos)
      << calibration_file_error("K1", k_nan_cx);
  EXPECT_NE(calibration_file_error("K2", k_nan_cx).find(": K2: "), std::string::npos);
  EXPECT_NE(calibration_file_error("D2", matrix_text(1, 5, "0., .inf, 0., 0., 0."))
                .find(": D2: coefficient 1 is inf"),
            std::string::npos);
  EXPECT_NE(calibration_file_error("R", matrix_text(3, 3, "2., 0., 0., 0., 2., 0., 0., 0., 2."))
                .find(": R: not a rotation"),
            std::string::npos);
  EXPECT_NE(calibration_file_error("T", matrix_text(3, 1, "-0.12, .nan, 0.")).find(": T: T(1)"),
            std::string::npos);
  EXPECT_NE(calibration_file_error("image_width", "-640").find(": image_width: expected"),
            std::string::npos);
  EXPECT_NE(calibration_file_error("image_width", "640.5").find(": image_width: expected"),
            std::string::npos);
}

}  // namespace
}  // namespace stepguard::calibration_faults_test
