#include "drivers/imu_frame_source.h"

namespace stepguard {

ImuFrameSource::ImuFrameSource(FrameSource& cameras, ImuStream& imu,
                               const cv::Matx33d& camera_from_imu)
    : cameras_(cameras), imu_(imu), gyro_(camera_from_imu) {}

bool ImuFrameSource::read(StereoFrame& frame) {
  if (!cameras_.read(frame)) {
    return false;
  }
  for (;;) {
    if (!have_pending_ && !imu_.pop(pending_)) {
      break;
    }
    have_pending_ = true;
    if (pending_.t_ns > frame.t_ns) {
      break;  // after this frame's exposure: the next frame's
    }
    gyro_.add(pending_);
    have_pending_ = false;
  }
  frame.gyro = gyro_.take();
  return true;
}

}  // namespace stepguard
