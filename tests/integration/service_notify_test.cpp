// `stepguard run` as systemd sees it (Type=notify, WatchdogSec=): the test plays systemd's
// part, a datagram socket in NOTIFY_SOCKET, and checks what the service says and when:
// READY=1 once the first frame is through, STATUS=, WATCHDOG=1 pings, a reload refused
// for a file with an error (the old config keeps running), a reload taken for a good one,
// STOPPING=1 on SIGTERM.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_paths.h"
#include "walk_fixture.h"

namespace stepguard::testing {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// systemd's end of sd_notify(3).
class NotifySocket {
 public:
  explicit NotifySocket(const fs::path& path) : path_(path) {
    fs::remove(path_);
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::snprintf(address.sun_path, sizeof address.sun_path, "%s", path_.c_str());
    EXPECT_EQ(::bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
    timeval timeout{0, 100'000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  }
  ~NotifySocket() {
    ::close(fd_);
    fs::remove(path_);
  }
  // Messages until one starts with `want` (kept in seen()), or the time is up.
  bool wait_for(const std::string& want, double seconds) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < deadline) {
      char buffer[4096];
      const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
      if (n <= 0) {
        continue;
      }
      seen_.emplace_back(buffer, static_cast<std::size_t>(n));
      seen_at_.push_back(Clock::now());
      if (seen_.back().rfind(want, 0) == 0) {
        return true;
      }
    }
    return false;
  }
  // Messages until `n` of them start with `prefix` (counting those seen already), or the
  // time is up.
  bool wait_for_count(const std::string& prefix, int n, double seconds) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
    while (count(prefix) < n && Clock::now() < deadline) {
      char buffer[4096];
      const ssize_t n_read = ::recv(fd_, buffer, sizeof buffer, 0);
      if (n_read > 0) {
        seen_.emplace_back(buffer, static_cast<std::size_t>(n_read));
        seen_at_.push_back(Clock::now());
      }
    }
    return count(prefix) >= n;
  }
  int count(const std::string& prefix) const {
    int n = 0;
    for (const std::string& m : seen_) {
      n += m.rfind(prefix, 0) == 0;
    }
    return n;
  }
  // The median time between messages starting with `prefix`, s (-1 with fewer than two).
  double median_gap_s(const std::string& prefix) const {
    std::vector<double> gaps;
    std::optional<Clock::time_point> last;
    for (std::size_t i = 0; i < seen_.size(); ++i) {
      if (seen_[i].rfind(prefix, 0) == 0) {
        if (last) {
          gaps.push_back(std::chrono::duration<double>(seen_at_[i] - *last).count());
        }
        last = seen_at_[i];
      }
    }
    if (gaps.empty()) {
      return -1.0;
    }
    std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2),
                     gaps.end());
    return gaps[gaps.size() / 2];
  }
  void forget() {
    seen_.clear();
    seen_at_.clear();
  }
  const std::vector<std::string>& seen() const { return seen_; }

 private:
  fs::path path_;
  int fd_ = -1;
  std::vector<std::string> seen_;
  std::vector<Clock::time_point> seen_at_;  // when each of seen_ came
};

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

TEST(ServiceNotify, ReadyWatchdogReloadAndStopAsSystemdSeesThem) {
  const fs::path walk = generated_walk("curb-12cm", 640, 480);
  const fs::path dir =
      fs::temp_directory_path() / ("stepguard-notify-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path config = dir / "site.yaml";
  const std::string source = "source:\n  path: \"" + walk.string() + "\"\n  loop: true\n";
  const std::string outputs_off = "audio:\n  enabled: false\nhaptics:\n  enabled: false\n";
  const std::string good = source + outputs_off;
  write_file(config, good);
  NotifySocket systemd(dir / "notify");
  const fs::path log = dir / "stderr.log";

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setenv("NOTIFY_SOCKET", (dir / "notify").c_str(), 1);
    ::setenv("WATCHDOG_USEC", "400000", 1);
    ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
    std::FILE* err = std::freopen(log.c_str(), "w", stderr);
    (void)err;
    ::execl(STEPGUARD_BINARY, STEPGUARD_BINARY, "run", "-c", config.c_str(),
            static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  // READY=1 comes once the first frame is through: after "pipeline ready", with a frame.
  ASSERT_TRUE(systemd.wait_for("READY=1", 60.0)) << read_file(log);
  EXPECT_NE(read_file(log).find("ready (SOURCE="), std::string::npos) << read_file(log);
  systemd.forget();
  // Waits are bounds for a hang, not timings: a slow or loaded machine takes longer.
  ASSERT_TRUE(systemd.wait_for("STATUS=", 30.0));
  EXPECT_NE(systemd.seen().back().find("frames/s, cue "), std::string::npos)
      << systemd.seen().back();
  // Half of WatchdogSec: a ping every 0.2 s. Counted, and their rate bounded loosely (the
  // service's loop wakes every 50 ms): a service pinging at WatchdogSec (0.4 s) or slower
  // would be killed by systemd under the least load, and fails here.
  EXPECT_TRUE(systemd.wait_for_count("WATCHDOG=1", 5, 30.0)) << "the watchdog was not fed";
  const double gap_s = systemd.median_gap_s("WATCHDOG=1");
  std::printf("watchdog pings: median %.3f s apart\n", gap_s);
  EXPECT_GT(gap_s, 0.0);
  EXPECT_LT(gap_s, 0.4) << "pings no more often than WatchdogSec";

  // A file with an error: refused by name, line and column; the service goes on.
  write_file(config, good + "mount:\n  tilt_deg: 400\n");
  systemd.forget();
  ::kill(child, SIGHUP);
  ASSERT_TRUE(systemd.wait_for("RELOADING=1", 30.0));
  ASSERT_TRUE(systemd.wait_for("READY=1", 30.0));
  systemd.forget();
  EXPECT_TRUE(systemd.wait_for_count("WATCHDOG=1", 3, 30.0))
      << "the service stopped after a bad reload";
  const std::string refused = read_file(log);
  EXPECT_NE(refused.find("reload refused, the running configuration is kept"), std::string::npos)
      << refused;
  const auto good_lines = std::count(good.begin(), good.end(), '\n');
  EXPECT_NE(refused.find("site.yaml:" + std::to_string(good_lines + 2) + ":13: mount.tilt_deg"),
            std::string::npos)
      << refused;

  // A good file: the stages are built again from it.
  write_file(config, good + "rectifier:\n  width_px: 160\n  height_px: 120\n");
  systemd.forget();
  ::kill(child, SIGHUP);
  ASSERT_TRUE(systemd.wait_for("RELOADING=1", 30.0));
  // The rebuild sends no pings: the watchdog is given 30 s for it, and WatchdogSec= back
  // with the READY=1 after it.
  EXPECT_NE(systemd.seen().back().find("\nWATCHDOG_USEC=30000000"), std::string::npos)
      << systemd.seen().back();
  ASSERT_TRUE(systemd.wait_for("READY=1", 30.0)) << read_file(log);
  EXPECT_NE(systemd.seen().back().find("\nWATCHDOG_USEC=400000"), std::string::npos)
      << systemd.seen().back();
  const std::string reloaded = read_file(log);
  EXPECT_NE(reloaded.find("reloading the configuration"), std::string::npos);
  EXPECT_NE(reloaded.find("WIDTH=160 HEIGHT=120"), std::string::npos) << reloaded;

  // A file that loads but cannot run (its calibration is not there): found only when the
  // pipeline is rebuilt, after the old one stopped. The service goes back to the
  // configuration that ran instead of exiting.
  write_file(config, source + "  calibration_file: /nonexistent/stereo.yaml\n" + outputs_off);
  systemd.forget();
  ::kill(child, SIGHUP);
  ASSERT_TRUE(systemd.wait_for("RELOADING=1", 30.0));
  ASSERT_TRUE(systemd.wait_for("READY=1", 30.0)) << read_file(log);
  systemd.forget();
  EXPECT_TRUE(systemd.wait_for_count("WATCHDOG=1", 3, 30.0))
      << "the service stopped after a reload it could not run";
  const std::string restored = read_file(log);
  EXPECT_NE(restored.find("the reloaded configuration cannot run, the one before is restored"),
            std::string::npos)
      << restored;
  EXPECT_NE(restored.find("/nonexistent/stereo.yaml"), std::string::npos) << restored;

  systemd.forget();
  ::kill(child, SIGTERM);
  EXPECT_TRUE(systemd.wait_for("STOPPING=1", 30.0));
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_file(log);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stepguard::testing
