#include "pipeline/ground/gyro_integrator.h"

namespace stepguard {

GyroIntegrator::GyroIntegrator(const cv::Matx33d& camera_from_imu, std::int64_t max_gap_ns)
    : camera_from_imu_(camera_from_imu), max_gap_ns_(max_gap_ns) {}

void GyroIntegrator::add(const ImuSample& sample) {
  const cv::Vec3d rate = camera_from_imu_ * sample.gyro_rad_s;
  if (have_last_ && sample.t_ns <= last_t_ns_) {
    return;
  }
  if (!have_last_ || sample.t_ns - last_t_ns_ > max_gap_ns_) {
    // The first sample, or the first after a stall: the interval starts here.
    ++epoch_;
    integral_rad_ = cv::Vec3d();
    open_ = GyroInterval{sample.t_ns, sample.t_ns, 1, cv::Vec3d(), epoch_, integral_rad_};
  } else {
    const double dt_s = static_cast<double>(sample.t_ns - last_t_ns_) * 1e-9;
    const cv::Vec3d step = 0.5 * dt_s * (last_rate_ + rate);
    open_.rotation_rad += step;
    integral_rad_ += step;
    open_.integral_rad = integral_rad_;
    open_.end_ns = sample.t_ns;
    ++open_.samples;
  }
  have_last_ = true;
  last_t_ns_ = sample.t_ns;
  last_rate_ = rate;
}

GyroInterval GyroIntegrator::take() {
  const GyroInterval taken = open_;
  open_ = have_last_ ? GyroInterval{last_t_ns_, last_t_ns_, 1, cv::Vec3d(), epoch_, integral_rad_}
                     : GyroInterval{};
  return taken;
}

void GyroIntegrator::reset() {
  have_last_ = false;
  open_ = GyroInterval{};
}

}  // namespace stepguard
