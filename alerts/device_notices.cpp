#include "alerts/device_notices.h"

#include <algorithm>

namespace stepguard {

DeviceNotices::DeviceNotices(double repeat_s)
    : repeat_ns_(static_cast<std::int64_t>(std::max(0.0, repeat_s) * 1e9)) {}

void DeviceNotices::set_lost(Notice notice, bool lost, std::int64_t now_ns) {
  if (notice == Notice::kNone) {
    return;
  }
  Device& device = devices_[index(notice)];
  if (lost && !device.lost) {
    device.next_ns = now_ns;  // told at once
    device.told = 0;
  }
  device.lost = lost;
}

Notice DeviceNotices::due(std::int64_t now_ns) {
  for (const Notice notice : {Notice::kImuLost, Notice::kAudioLost}) {
    Device& device = devices_[index(notice)];
    if (!device.lost || now_ns < device.next_ns || (repeat_ns_ == 0 && device.told > 0)) {
      continue;
    }
    ++device.told;
    device.next_ns = now_ns + repeat_ns_;
    return notice;
  }
  return Notice::kNone;
}

}  // namespace stepguard
