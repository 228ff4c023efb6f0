#pragma once

#include <stdexcept>
#include <string>

namespace stepguard {

// A sensor (camera, IMU) that cannot deliver as configured. `lost` tells a device that is
// gone or failing (missing node, ENODEV, EIO, nothing in time: worth reopening) from one
// that is there but refuses the configuration (a format or size it does not offer, not a
// capture device, a channel it lacks: reopening will not help, so at startup it is a
// configuration error).
class DeviceError : public std::runtime_error {
 public:
  DeviceError(const std::string& what, bool lost) : std::runtime_error(what), lost_(lost) {}
  bool lost() const { return lost_; }

 private:
  bool lost_;
};

}  // namespace stepguard
