#pragma once

#include <cstdint>
#include <string>

namespace stepguard {

// What the service tells systemd through sd_notify(3) (the unit is Type=notify):
// READY=1 once the first frame pair has been through the whole pipeline, STATUS= lines a
// tester sees in `systemctl status`, WATCHDOG=1 while every stage is alive, RELOADING=1
// before a reload (with the watchdog lengthened while the pipeline is rebuilt, restored
// at the READY=1 after it) and STOPPING=1 at the end. Outside systemd (no NOTIFY_SOCKET) every
// call does nothing, so `stepguard run` behaves the same from a shell.
class ServiceNotifier {
 public:
  ServiceNotifier();

  // WatchdogSec= is set for this process (WATCHDOG_USEC, WATCHDOG_PID).
  bool watchdog_enabled() const { return watchdog_usec_ > 0; }
  // How often to ping: half the watchdog's time, as sd_watchdog_enabled(3) advises.
  std::int64_t watchdog_period_ns() const {
    return static_cast<std::int64_t>(watchdog_usec_) * 500;
  }

  void ready();
  void reloading();
  void stopping();
  void status(const std::string& text);
  // Pings the watchdog when a period has passed since the last ping (now: CLOCK_MONOTONIC).
  void watchdog(std::int64_t now_ns);

 private:
  void notify(const std::string& state);

  // The watchdog's time while a reload rebuilds the pipeline.
  static constexpr std::uint64_t kReloadWatchdogUsec = 30'000'000;

  std::uint64_t watchdog_usec_ = 0;
  bool watchdog_extended_ = false;  // reloading() lengthened it; ready() restores it
  std::int64_t last_ping_ns_ = 0;
};

}  // namespace stepguard
