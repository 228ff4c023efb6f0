#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "tools/scenegen/scene.h"

namespace stepguard::scenegen {

// One ideal IMU reading in the camera's axes: how fast the camera turns (the walking
// motion differentiated through the renderer's own camera axes, so it agrees with the
// images) and the specific force it feels (gravity and the bob).
struct CameraInertia {
  cv::Vec3d gyro_rad_s;
  cv::Vec3d accel_m_s2;
};
CameraInertia camera_inertia_at(const Scene& scene, double t_s);

// How the model IMU sits (ImuModel): w_camera = R w_imu, R of camera axes "-y,-z,x".
cv::Matx33d model_camera_from_imu();

// Writes mav0/imu0/data.csv (EuRoC's columns, at scene.imu.rate_hz from first_t_ns to
// last_t_ns, with the model's bias and noise drawn from the scene's seed) and its
// sensor.yaml (T_BS with cam0 as the body frame). Throws OutputError.
void write_imu(const Scene& scene, std::int64_t first_t_ns, std::int64_t last_t_ns,
               const std::string& mav0_dir);

}  // namespace stepguard::scenegen
