#pragma once

#include <stdexcept>
#include <string>

namespace stepguard {

// A camera that cannot deliver frames as configured. `lost` tells a device that is gone
// or failing (missing node, ENODEV, EIO, no frame in time: worth reopening) from one that
// is there but refuses the configuration (a format or size it does not offer, not a
// capture device: reopening will not help, so at startup it is a configuration error).
class CameraError : public std::runtime_error {
 public:
  CameraError(const std::string& what, bool lost) : std::runtime_error(what), lost_(lost) {}
  bool lost() const { return lost_; }

 private:
  bool lost_;
};

}  // namespace stepguard
