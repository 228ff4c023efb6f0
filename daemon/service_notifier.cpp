#include "daemon/service_notifier.h"

#include <systemd/sd-daemon.h>

#include <algorithm>

namespace stepguard {

ServiceNotifier::ServiceNotifier() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) {
    watchdog_usec_ = usec;
  }
}

void ServiceNotifier::notify(const std::string& state) {
  sd_notify(0, state.c_str());
}

void ServiceNotifier::ready() {
  if (watchdog_extended_) {
    // Back to WatchdogSec= once the pipeline runs again.
    watchdog_extended_ = false;
    notify("READY=1\nWATCHDOG_USEC=" + std::to_string(watchdog_usec_));
    return;
  }
  notify("READY=1");
}

void ServiceNotifier::reloading() {
  // systemd 252 takes RELOADING=1 alone; MONOTONIC_USEC= (for Type=notify-reload) is newer.
  // Rebuilding the pipeline (stopping the stages, speaking the phrases ahead of time,
  // opening the devices) sends no pings and can take seconds on the board: the watchdog is
  // given kReloadWatchdogUsec for it (WATCHDOG_USEC=, systemd 236 and later), and a rebuild
  // that hangs is still caught.
  if (watchdog_enabled()) {
    watchdog_extended_ = true;
    notify("RELOADING=1\nWATCHDOG_USEC=" +
           std::to_string(std::max(kReloadWatchdogUsec, watchdog_usec_)));
    return;
  }
  notify("RELOADING=1");
}

void ServiceNotifier::stopping() {
  notify("STOPPING=1");
}

void ServiceNotifier::status(const std::string& text) {
  notify("STATUS=" + text);
}

void ServiceNotifier::watchdog(std::int64_t now_ns) {
  if (!watchdog_enabled() || now_ns - last_ping_ns_ < watchdog_period_ns()) {
    return;
  }
  last_ping_ns_ = now_ns;
  notify("WATCHDOG=1");
}

}  // namespace stepguard
