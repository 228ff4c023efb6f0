#include "tools/scenegen/imu.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "tools/scenegen/labels.h"
#include "tools/scenegen/motion.h"
#include "tools/scenegen/render.h"
#include "tools/scenegen/sequence.h"

namespace stepguard::scenegen {

namespace {

constexpr double kGravity = 9.81;
constexpr double kDegree = std::numbers::pi / 180.0;

// The camera-to-world rotation at t_s: the renderer's axes as columns.
cv::Matx33d camera_to_world(const Scene& scene, double t_s) {
  const MotionOffset motion = motion_at(scene, t_s);
  CameraPose pose;
  pose.tilt_deg = scene.rig.tilt_deg + motion.tilt_deg;
  pose.roll_deg = motion.roll_deg;
  const Renderer::Axes a = Renderer::axes_of(pose);
  return {a.x.x, a.y.x, a.z.x, a.x.y, a.y.y, a.z.y, a.x.z, a.y.z, a.z.z};
}

}  // namespace

cv::Matx33d model_camera_from_imu() {
  return {0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0};
}

CameraInertia camera_inertia_at(const Scene& scene, double t_s) {
  // dR/dt = R [w]x for a rate w in the turning (camera) frame: [w]x = R^T dR/dt.
  constexpr double h = 1e-4;
  const cv::Matx33d r = camera_to_world(scene, t_s);
  const cv::Matx33d r_dot =
      (camera_to_world(scene, t_s + h) - camera_to_world(scene, t_s - h)) * (0.5 / h);
  const cv::Matx33d w = r.t() * r_dot;
  CameraInertia out;
  out.gyro_rad_s =
      cv::Vec3d(0.5 * (w(2, 1) - w(1, 2)), 0.5 * (w(0, 2) - w(2, 0)), 0.5 * (w(1, 0) - w(0, 1)));
  // The world's y is up; the walk is straight and steady, so the only acceleration is the
  // bob's. An accelerometer measures a - g.
  constexpr double k = 1e-3;
  const double bob_accel =
      (motion_at(scene, t_s + k).height_m - 2.0 * motion_at(scene, t_s).height_m +
       motion_at(scene, t_s - k).height_m) /
      (k * k);
  out.accel_m_s2 = r.t() * cv::Vec3d(0.0, kGravity + bob_accel, 0.0);
  return out;
}

void write_imu(const Scene& scene, std::int64_t first_t_ns, std::int64_t last_t_ns,
               const std::string& mav0_dir) {
  const ImuModel& model = scene.imu;
  const std::filesystem::path dir = std::filesystem::path(mav0_dir) / "imu0";
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  const cv::Matx33d camera_from_imu = model_camera_from_imu();
  const cv::Matx33d imu_from_camera = camera_from_imu.t();
  {
    std::ofstream yaml(dir / "sensor.yaml");
    yaml << "# General sensor definitions.\nsensor_type: imu\ncomment: stepguard-scenegen "
            "synthetic IMU, x forward, y left, z up\n\n"
         << "# Sensor extrinsics wrt. the body-frame (the body frame is cam0's).\nT_BS:\n"
         << "  cols: 4\n  rows: 4\n  data: [";
    for (int i = 0; i < 16; ++i) {
      const int r = i / 4, c = i % 4;
      yaml << (i == 0 ? "" : ", ") << (r < 3 && c < 3 ? camera_from_imu(r, c) : r == c ? 1.0 : 0.0);
    }
    const double root_hz = std::sqrt(model.rate_hz);
    yaml << "]\nrate_hz: " << model.rate_hz
         << "\ngyroscope_noise_density: " << model.gyro_noise_dps * kDegree / root_hz
         << "\naccelerometer_noise_density: " << model.accel_noise_m_s2 / root_hz << "\n";
    if (!yaml.flush()) {
      throw OutputError("cannot write " + (dir / "sensor.yaml").string());
    }
  }
  std::ofstream csv(dir / "data.csv");
  csv << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
         "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  csv.precision(9);
  std::mt19937_64 random(scene.seed * 7'777'777ULL + 3);
  std::normal_distribution<double> gyro_noise(0.0, model.gyro_noise_dps * kDegree);
  std::normal_distribution<double> accel_noise(0.0, model.accel_noise_m_s2);
  const cv::Vec3d bias(model.gyro_bias_dps[0] * kDegree, model.gyro_bias_dps[1] * kDegree,
                       model.gyro_bias_dps[2] * kDegree);
  const double period_ns = 1e9 / model.rate_hz;
  for (std::int64_t i = 0;; ++i) {
    const std::int64_t t_ns = first_t_ns + std::llround(static_cast<double>(i) * period_ns);
    if (t_ns > last_t_ns) {
      break;
    }
    const CameraInertia ideal =
        camera_inertia_at(scene, static_cast<double>(t_ns - kFirstTimestampNs) * 1e-9);
    const cv::Vec3d gyro = imu_from_camera * ideal.gyro_rad_s + bias;
    const cv::Vec3d accel = imu_from_camera * ideal.accel_m_s2;
    csv << t_ns;
    for (int k = 0; k < 3; ++k) {
      csv << ',' << gyro[k] + gyro_noise(random);
    }
    for (int k = 0; k < 3; ++k) {
      csv << ',' << accel[k] + accel_noise(random);
    }
    csv << '\n';
  }
  if (!csv.flush()) {
    throw OutputError("cannot write " + (dir / "data.csv").string());
  }
}

}  // namespace stepguard::scenegen
