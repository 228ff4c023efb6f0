#include "drivers/calibration_io.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "drivers/recording_error.h"

namespace stepguard {

namespace {

struct CameraSensor {
  CameraModel model;
  cv::Matx44d T_BS = cv::Matx44d::eye();
  cv::Size resolution;
};

[[noreturn]] void fail(const std::string& file, const YAML::Node& node, const std::string& key,
                       const std::string& what) {
  std::ostringstream message;
  message << file;
  if (node.IsDefined() && node.Mark().line >= 0) {
    message << ":" << node.Mark().line + 1 << ":" << node.Mark().column + 1;
  }
  message << ": " << key << ": " << what;
  throw RecordingError(message.str());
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
    try {
      values.push_back(item.as<double>());
    } catch (const YAML::Exception&) {
      fail(file, item, key, "'" + item.Scalar() + "' is not a number");
    }
  }
  return values;
}

// A sensor.yaml as a map: EuRoC's files begin with OpenCV's "%YAML:1.0" directive, which
// is not YAML 1.2.
YAML::Node load_sensor_yaml(const std::string& file, const std::string& what) {
  std::ifstream in(file);
  if (!in) {
    throw RecordingError(file + ": cannot open the " + what + "'s sensor.yaml");
  }
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  if (yaml.rfind("%YAML:", 0) == 0) {
    yaml.replace(0, yaml.find('\n'), "");
  }
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw RecordingError(file + ":" + std::to_string(e.mark.line + 1) + ":" +
                         std::to_string(e.mark.column + 1) + ": " + e.msg);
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
  return m;
}

CameraSensor read_sensor(const std::string& file) {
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
  const auto intrinsics = numbers(file, root, "intrinsics", 4);
  sensor.model.K =
      cv::Matx33d(intrinsics[0], 0, intrinsics[2], 0, intrinsics[1], intrinsics[3], 0, 0, 1);
  const YAML::Node coefficients = root["distortion_coefficients"];
  const std::size_t n = coefficients.IsSequence() ? coefficients.size() : 4;
  sensor.model.D = numbers(file, root, "distortion_coefficients", n == 5 ? 5 : 4);
  const auto resolution = numbers(file, root, "resolution", 2);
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
  if (cv::norm(calibration.T) < 1e-6) {
    throw RecordingError(right_file + ": T_BS: the cameras have no baseline");
  }
  return calibration;
}

std::optional<cv::Matx33d> read_euroc_camera_from_imu(const std::string& mav0_dir) {
  const std::string imu_file = mav0_dir + "/imu0/sensor.yaml";
  if (!std::filesystem::exists(imu_file)) {
    return std::nullopt;
  }
  const YAML::Node imu_root = load_sensor_yaml(imu_file, "IMU");
  const cv::Matx33d body_from_imu = read_t_bs(imu_file, imu_root).get_minor<3, 3>(0, 0);
  const cv::Matx33d should_be_identity = body_from_imu.t() * body_from_imu;
  if (cv::norm(should_be_identity - cv::Matx33d::eye()) > 1e-3 ||
      cv::determinant(body_from_imu) < 0.0) {
    fail(imu_file, imu_root["T_BS"], "T_BS", "its rotation part is not a rotation");
  }
  // A recording calibrated by a file of its own may lack cam0's sensor.yaml: its body
  // frame is then taken to be cam0's, as stepguard record writes it.
  const std::string camera_file = mav0_dir + "/cam0/sensor.yaml";
  const cv::Matx33d body_from_camera =
      std::filesystem::exists(camera_file)
          ? read_t_bs(camera_file, load_sensor_yaml(camera_file, "camera")).get_minor<3, 3>(0, 0)
          : cv::Matx33d::eye();
  // w_body = R_BI w_imu and w_body = R_BC w_camera, so w_camera = R_BC^T R_BI w_imu.
  return body_from_camera.t() * body_from_imu;
}

StereoCalibration read_calibration_file(const std::string& path) {
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw RecordingError(path + ": " + e.msg);
  }
  if (!fs.isOpened()) {
    throw RecordingError(path + ": cannot open the calibration file");
  }
  StereoCalibration c;
  const auto read_matrix = [&](const char* key, cv::Mat& out) {
    fs[key] >> out;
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
  const int width = static_cast<int>(fs["image_width"]);
  const int height = static_cast<int>(fs["image_height"]);
  if (width <= 0 || height <= 0) {
    throw RecordingError(path + ": image_width and image_height must be positive");
  }
  c.image_size = cv::Size(width, height);
  return c;
}

void write_calibration_file(const std::string& path, const StereoCalibration& c) {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) {
    throw RecordingError(path + ": cannot write the calibration file");
  }
  fs << "image_width" << c.image_size.width << "image_height" << c.image_size.height;
  fs << "K1" << cv::Mat(c.left.K) << "D1" << cv::Mat(c.left.D);
  fs << "K2" << cv::Mat(c.right.K) << "D2" << cv::Mat(c.right.D);
  fs << "R" << cv::Mat(c.R) << "T" << cv::Mat(c.T);
}

}  // namespace stepguard
