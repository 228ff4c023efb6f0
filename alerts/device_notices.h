#pragma once

#include <array>
#include <cstdint>

#include "alerts/cue.h"

namespace stepguard {

// When to tell the user of a device lost while the cameras still see (alerts/cue.h,
// Notice): at once when it goes, then every repeat_s while it stays gone (repeat_s 0: once),
// and nothing when it returns (the journal says so). A person who walks on with a device
// half working must know it, without the notice drowning what lies ahead.
//
// Pure logic over the time passed in: tests drive the clock.
class DeviceNotices {
 public:
  explicit DeviceNotices(double repeat_s);

  // The device behind `notice` is lost (true) or back (false), as of now_ns.
  void set_lost(Notice notice, bool lost, std::int64_t now_ns);
  // A notice due at now_ns, now counted as told; kNone when none is. Call until kNone.
  Notice due(std::int64_t now_ns);

  bool lost(Notice notice) const { return devices_[index(notice)].lost; }
  // Times the notice was told during the current loss.
  int told(Notice notice) const { return devices_[index(notice)].told; }

 private:
  struct Device {
    bool lost = false;
    std::int64_t next_ns = 0;  // when it is due again
    int told = 0;
  };
  static std::size_t index(Notice notice) { return static_cast<std::size_t>(notice); }

  std::array<Device, 3> devices_{};  // by Notice; kNone unused
  std::int64_t repeat_ns_;
};

}  // namespace stepguard
