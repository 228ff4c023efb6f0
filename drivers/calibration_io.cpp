#include "drivers/calibration_io.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "drivers/file_io.h"
#include "drivers/recording_error.h"
#include "pipeline/geometry/calibration_check.h"

namespace stepguard {

namespace {

struct CameraSensor {
  CameraModel model;
  cv::Matx44d T_BS = cv::Matx44d::eye();
  cv::Size resolution;
  // "FILE:LINE:COLUMN: KEY" of the values, for a fault found once both cameras are read.
  std::string intrinsics_at, distortion_at, resolution_at, t_bs_at;
};

std::string where(const std::string& file, const YAML::Node& node, const std::string& key) {
  std::string at = file;
  if (node.IsDefined() && node.Mark().line >= 0) {
    at += ":" + std::to_string(node.Mark().line + 1) + ":" + std::to_string(node.Mark().column + 1);
  }
  return at + ": " + key;
}

[[noreturn]] void fail(const std::string& file, const YAML::Node& node, const std::string& key,
                       const std::string& what) {
  throw RecordingError(where(file, node, key) + ": " + what);
}

// A yaml-cpp error as a RecordingError naming the file, line and column.
[[noreturn]] void fail_yaml(const std::string& file, const YAML::Exception& e) {
  throw RecordingError(file + ":" + std::to_string(e.mark.line + 1) + ":" +
                       std::to_string(e.mark.column + 1) + ": " + e.msg);
}

std::vector<double> numbers(const std::string& file, const YAML::Node& parent,
                            const std::string& key, std::size_t count) {
  const YAML::Node node = parent[key];
  if (!node.IsDefined()) {
    fail(file, parent, key, "missing");
  }
  if (!node.IsSequence() || node.size() != count) {
    fail(file, node, key, "expected a list of " + std::to_string(count) + " numbers");
  }
  std::vector<double> values;
  for (const YAML::Node& item : node) {
    double value = 0.0;
    try {
      value = item.as<double>();
    } catch (const YAML::Exception&) {
      fail(file, item, key, "'" + item.Scalar() + "' is not a number");
    }
    // yaml-cpp reads .nan and .inf as numbers; no geometry is made of them.
    if (!std::isfinite(value)) {
      fail(file, item, key, "'" + item.Scalar() + "' is not a finite number");
    }
    values.push_back(value);
  }
  return values;
}

// A sensor.yaml as a map: EuRoC's files begin with OpenCV's "%YAML:1.0" directive, which
// is not YAML 1.2.
YAML::Node load_sensor_yaml(const std::string& file, const std::string& what) {
  std::string yaml;
  std::string error;
  if (!read_regular_file(file, kMaxSensorYamlBytes, yaml, error)) {
    throw RecordingError(file + ": cannot open the " + what + "'s sensor.yaml: " + error);
  }
  if (yaml.rfind("%YAML:", 0) == 0) {
    yaml.replace(0, yaml.find('\n'), "");
  }
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    fail_yaml(file, e);
  }
  if (!root.IsMap()) {
    fail(file, root, "sensor.yaml", "expected a map of " + what + " settings");
  }
  return root;
}

cv::Matx44d read_t_bs(const std::string& file, const YAML::Node& root) {
  const YAML::Node t_bs = root["T_BS"];
  if (!t_bs.IsDefined() || !t_bs.IsMap()) {
    fail(file, root, "T_BS", "missing (a 4x4 matrix with rows, cols and data)");
  }
  const auto data = numbers(file, t_bs, "data", 16);
  cv::Matx44d m;
  for (int i = 0; i < 16; ++i) {
    m(i / 4, i % 4) = data[static_cast<std::size_t>(i)];
  }
  if (m(3, 0) != 0.0 || m(3, 1) != 0.0 || m(3, 2) != 0.0 || m(3, 3) != 1.0) {
    fail(file, t_bs["data"], "T_BS", "its last row is not 0, 0, 0, 1");
  }
  if (const auto why = check_rotation(m.get_minor<3, 3>(0, 0))) {
    fail(file, t_bs["data"], "T_BS", "its rotation part is " + *why);
  }
  return m;
}

CameraSensor read_sensor_fields(const std::string& file);

// yaml-cpp throws its own exceptions for lookups in nodes of the wrong kind (a fuzz
// finding): they become a RecordingError naming the file.
CameraSensor read_sensor(const std::string& file) {
  try {
    return read_sensor_fields(file);
  } catch (const YAML::Exception& e) {
    fail_yaml(file, e);
  }
}

CameraSensor read_sensor_fields(const std::string& file) {
  const YAML::Node root = load_sensor_yaml(file, "camera");
  CameraSensor sensor;
  const YAML::Node model = root["camera_model"];
  if (model.IsDefined() && model.Scalar() != "pinhole") {
    fail(file, model, "camera_model", "'" + model.Scalar() + "' is not supported (pinhole only)");
  }
  const YAML::Node distortion_model = root["distortion_model"];
  if (distortion_model.IsDefined() && distortion_model.Scalar() != "radial-tangential" &&
      distortion_model.Scalar() != "radtan") {
    fail(file, distortion_model, "distortion_model",
         "'" + distortion_model.Scalar() + "' is not supported (radial-tangential only)");
  }
  sensor.intrinsics_at = where(file, root["intrinsics"], "intrinsics");
  sensor.distortion_at = where(file, root["distortion_coefficients"], "distortion_coefficients");
  sensor.resolution_at = where(file, root["resolution"], "resolution");
  sensor.t_bs_at = where(file, root["T_BS"], "T_BS");
  const auto intrinsics = numbers(file, root, "intrinsics", 4);
  sensor.model.K =
      cv::Matx33d(intrinsics[0], 0, intrinsics[2], 0, intrinsics[1], intrinsics[3], 0, 0, 1);
  const YAML::Node coefficients = root["distortion_coefficients"];
  const std::size_t n = coefficients.IsSequence() ? coefficients.size() : 4;
  sensor.model.D = numbers(file, root, "distortion_coefficients", n == 5 ? 5 : 4);
  const auto resolution = numbers(file, root, "resolution", 2);
  for (const double side : resolution) {
    if (side != std::floor(side) || side < 1.0 || side > CalibrationLimits{}.max_side_px) {
      fail(file, root["resolution"], "resolution",
           "expected two whole numbers of 1 to " + std::to_string(CalibrationLimits{}.max_side_px) +
               " px");
    }
  }
  sensor.resolution = cv::Size(static_cast<int>(resolution[0]), static_cast<int>(resolution[1]));
  sensor.T_BS = read_t_bs(file, root);
  return sensor;
}

}  // namespace

StereoCalibration read_euroc_calibration(const std::string& mav0_dir) {
  const std::string left_file = mav0_dir + "/cam0/sensor.yaml";
  const std::string right_file = mav0_dir + "/cam1/sensor.yaml";
  const CameraSensor left = read_sensor(left_file);
  const CameraSensor right = read_sensor(right_file);
  if (left.resolution != right.resolution) {
    throw RecordingError(right_file + ": resolution differs from " + left_file);
  }
  StereoCalibration calibration;
  calibration.left = left.model;
  calibration.right = right.model;
  calibration.image_size = left.resolution;
  // Body-frame poses of both cameras: X1 = T_BS1^-1 T_BS0 X0.
  const cv::Matx44d right_from_left = right.T_BS.inv() * left.T_BS;
  calibration.R = right_from_left.get_minor<3, 3>(0, 0);
  calibration.T = cv::Vec3d(right_from_left(0, 3), right_from_left(1, 3), right_from_left(2, 3));
  if (const auto fault = check_stereo_calibration(calibration)) {
    const std::string* at = &right.t_bs_at;  // R and T: cam1's pose relative to cam0's
    switch (fault->part) {
      case CalibrationPart::kImageSize:
        at = &left.resolution_at;
        break;
      case CalibrationPart::kLeftK:
        at = &left.intrinsics_at;
        break;
      case CalibrationPart::kLeftD:
        at = &left.distortion_at;
        break;
      case CalibrationPart::kRightK:
        at = &right.intrinsics_at;
        break;
      case CalibrationPart::kRightD:
        at = &right.distortion_at;
        break;
      case CalibrationPart::kR:
      case CalibrationPart::kT:
        break;
    }
    throw RecordingError(*at + ": " + fault->what);
  }
  return calibration;
}

std::optional<cv::Matx33d> read_euroc_camera_from_imu(const std::string& mav0_dir) {
  const std::string imu_file = mav0_dir + "/imu0/sensor.yaml";
  if (!std::filesystem::exists(imu_file)) {
    return std::nullopt;
  }
  const auto pose_of = [](const std::string& file, const char* what) {
    try {
      return read_t_bs(file, load_sensor_yaml(file, what)).get_minor<3, 3>(0, 0);
    } catch (const YAML::Exception& e) {  // as in read_sensor()
      fail_yaml(file, e);
    }
  };
  const cv::Matx33d body_from_imu = pose_of(imu_file, "IMU");
  // A recording calibrated by a file of its own may lack cam0's sensor.yaml: its body
  // frame is then taken to be cam0's, as stepguard record writes it.
  const std::string camera_file = mav0_dir + "/cam0/sensor.yaml";
  const cv::Matx33d body_from_camera =
      std::filesystem::exists(camera_file) ? pose_of(camera_file, "camera") : cv::Matx33d::eye();
  // w_body = R_BI w_imu and w_body = R_BC w_camera, so w_camera = R_BC^T R_BI w_imu.
  return body_from_camera.t() * body_from_imu;
}

namespace {
StereoCalibration read_calibration_fields(const cv::FileStorage& fs, const std::string& path);
}  // namespace

StereoCalibration read_calibration_file(const std::string& path) {
  std::string text;
  std::string error;
  if (!read_regular_file(path, kMaxSensorYamlBytes, text, error)) {
    throw RecordingError(path + ": cannot open the calibration file: " + error);
  }
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw RecordingError(path + ": " + e.msg);
  } catch (const std::exception& e) {  // its parser throws std::length_error too (a fuzz finding)
    throw RecordingError(path + ": not a calibration file (" + e.what() + ")");
  }
  if (!fs.isOpened()) {
    throw RecordingError(path + ": cannot open the calibration file");
  }
  // A lookup in a node that is no map is an OpenCV assertion (a fuzz finding).
  if (!fs.root().isMap()) {
    throw RecordingError(path +
                         ": expected a map of image_width, image_height, K1, D1, K2, D2, R "
                         "and T");
  }
  try {
    return read_calibration_fields(fs, path);
  } catch (const cv::Exception& e) {
    throw RecordingError(path + ": " + e.err);
  }
}

namespace {

StereoCalibration read_calibration_fields(const cv::FileStorage& fs, const std::string& path) {
  StereoCalibration c;
  const auto read_matrix = [&](const char* key, cv::Mat& out) {
    // The declared shape first: OpenCV allocates rows x cols before it reads the data, and
    // a "rows:" that is no number becomes a size of its own (tests/fuzz/regressions).
    const cv::FileNode node = fs[key];
    if (node.isMap()) {
      const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
      if (!rows.isInt() || !cols.isInt() || static_cast<int>(rows) < 1 ||
          static_cast<int>(cols) < 1 || static_cast<int>(rows) > 16 ||
          static_cast<int>(cols) > 16 || !data.isSeq() ||
          data.size() !=
              static_cast<std::size_t>(static_cast<int>(rows) * static_cast<int>(cols))) {
        throw RecordingError(path + ": " + key +
                             ": expected a matrix of 1 to 16 rows and columns, with rows x cols "
                             "numbers in data");
      }
    }
    try {
      node >> out;
    } catch (const cv::Exception& e) {
      throw RecordingError(path + ": " + key + ": " + e.msg);
    }
    if (out.empty()) {
      throw RecordingError(path + ": " + key + ": missing");
    }
    out.convertTo(out, CV_64F);
  };
  cv::Mat K1, D1, K2, D2, R, T;
  read_matrix("K1", K1);
  read_matrix("D1", D1);
  read_matrix("K2", K2);
  read_matrix("D2", D2);
  read_matrix("R", R);
  read_matrix("T", T);
  const auto distortion_count_ok = [](const cv::Mat& d) {
    const std::size_t n = d.total();
    return n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
  };
  if (K1.size() != cv::Size(3, 3) || K2.size() != cv::Size(3, 3) || R.size() != cv::Size(3, 3) ||
      T.total() != 3 || !distortion_count_ok(D1) || !distortion_count_ok(D2)) {
    throw RecordingError(path +
                         ": K1, K2 and R must be 3x3, T 3x1, D1 and D2 4, 5, 8, 12 or 14 "
                         "coefficients");
  }
  c.left.K = cv::Matx33d(K1);
  c.right.K = cv::Matx33d(K2);
  c.R = cv::Matx33d(R);
  c.T = cv::Vec3d(T.reshape(1, 3));
  c.left.D.assign(D1.begin<double>(), D1.end<double>());
  c.right.D.assign(D2.begin<double>(), D2.end<double>());
  const auto read_side = [&](const char* key) {
    const cv::FileNode node = fs[key];
    const int max_side_px = CalibrationLimits{}.max_side_px;
    if (!node.isInt() || static_cast<int>(node) < 1 || static_cast<int>(node) > max_side_px) {
      throw RecordingError(path + ": " + key + ": expected a whole number of 1 to " +
                           std::to_string(max_side_px) + " px");
    }
    return static_cast<int>(node);
  };
  c.image_size = cv::Size(read_side("image_width"), read_side("image_height"));
  if (const auto fault = check_stereo_calibration(c)) {
    // The file's key of each CalibrationPart, in the enum's order.
    constexpr const char* kKeys[] = {"image_width", "K1", "D1", "K2", "D2", "R", "T"};
    const char* key = kKeys[static_cast<int>(fault->part)];
    throw RecordingError(path + ": " + key + ": " + fault->what);
  }
  return c;
}

}  // namespace

void write_calibration_file(const std::string& path, const StereoCalibration& c) {
  // Composed in memory, then written whole or not at all (a full disk is an error, never
  // an empty file that reads as the defaults).
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "image_width" << c.image_size.width << "image_height" << c.image_size.height;
  fs << "K1" << cv::Mat(c.left.K) << "D1" << cv::Mat(c.left.D);
  fs << "K2" << cv::Mat(c.right.K) << "D2" << cv::Mat(c.right.D);
  fs << "R" << cv::Mat(c.R) << "T" << cv::Mat(c.T);
  try {
    write_file_atomically(path, fs.releaseAndGetString());
  } catch (const std::runtime_error& e) {
    throw RecordingError(e.what());
  }
}

}  // namespace stepguard
