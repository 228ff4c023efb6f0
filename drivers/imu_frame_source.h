#pragma once

#include <opencv2/core.hpp>

#include "drivers/imu_stream.h"
#include "pipeline/ground/gyro_integrator.h"
#include "pipeline/runtime/frame_source.h"

namespace stepguard {

// Live cameras with the rig's IMU attached: each frame the cameras deliver carries the
// gyroscope's interval since the previous frame (StereoFrame::gyro), integrated from the
// IMU stream's samples up to the frame's capture time; later samples wait for the next
// frame. The cameras' and the IIO device's timestamps are both CLOCK_MONOTONIC (IioImu
// selects it), so no offset between them is estimated. Borrows both; allocates nothing.
class ImuFrameSource : public FrameSource {
 public:
  ImuFrameSource(FrameSource& cameras, ImuStream& imu, const cv::Matx33d& camera_from_imu);

  bool read(StereoFrame& frame) override;
  cv::Size frame_size() const override { return cameras_.frame_size(); }
  void cancel() override { cameras_.cancel(); }

 private:
  FrameSource& cameras_;
  ImuStream& imu_;
  GyroIntegrator gyro_;
  ImuSample pending_;  // the first sample after the last frame, held for the next
  bool have_pending_ = false;
};

}  // namespace stepguard
