// The motors on a real GPIO chip, through the kernel's character device and libgpiod: run
// in the system-test VM (tests/vm/run_device_vm.sh), where the gpio_recorder module logs
// every line change with its CLOCK_MONOTONIC time to the kernel log. Elsewhere there is no
// chip and the tests are skipped (STEPGUARD_GPIO_CHIP unset).
#include <fcntl.h>
#include <gpiod.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "alerts/haptic_player.h"
#include "daemon/alert_stage.h"
#include "drivers/gpiod_motor_lines.h"
#include "pipeline/runtime/clock.h"

namespace stepguard::gpio_chip_test {
namespace {

constexpr std::int64_t kMs = 1'000'000;

struct Edge {
  unsigned line = 0;
  int value = 0;
  std::int64_t t_ns = 0;
};

// The recorder's lines from the kernel log since it was opened.
class KernelLog {
 public:
  KernelLog() : fd_(open("/dev/kmsg", O_RDONLY | O_NONBLOCK)) {
    lseek(fd_, 0, SEEK_END);  // only what comes from now on
  }
  ~KernelLog() {
    if (fd_ >= 0) {
      close(fd_);
    }
  }
  // Every edge logged so far.
  const std::vector<Edge>& edges() {
    char record[1024];
    for (;;) {
      const ssize_t n = read(fd_, record, sizeof record - 1);
      if (n <= 0) {
        break;
      }
      record[n] = '\0';
      const char* at = std::strstr(record, "gpio_recorder: line ");
      Edge e;
      long long t = 0;
      if (at != nullptr &&
          std::sscanf(at, "gpio_recorder: line %u = %d at %lld ns", &e.line, &e.value, &t) == 3) {
        e.t_ns = t;
        seen_.push_back(e);
      }
    }
    return seen_;
  }
  // Reads until done(edges) holds, or 30 s: the VM (TCG) is slow, slower still under load,
  // and a test that waits for what it expects sees the same edges at any speed.
  template <typename Done>
  bool wait_for(Done&& done) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!done(edges())) {
      if (std::chrono::steady_clock::now() > deadline) {
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }
  bool ok() const { return fd_ >= 0; }

 private:
  int fd_;
  std::vector<Edge> seen_;
};

// Edges of `line` to `value` at or after from_ns.
std::size_t count_edges(const std::vector<Edge>& edges, unsigned line, int value,
                        std::int64_t from_ns) {
  return static_cast<std::size_t>(std::count_if(edges.begin(), edges.end(), [&](const Edge& e) {
    return e.line == line && e.value == value && e.t_ns >= from_ns;
  }));
}

// A motor edge is never early (a pattern runs from its cue), and on a slow or loaded VM may
// be late by the player's wake-up: this much is allowed, ten times what it takes unloaded.
constexpr std::int64_t kLateNs = 1000 * kMs;

const char* chip_name() {
  return std::getenv("STEPGUARD_GPIO_CHIP");
}

HapticParams recorder_params() {
  HapticParams p;
  p.chip = chip_name();
  p.left_line = 0;
  p.centre_line = 1;
  p.right_line = 2;
  return p;
}

TEST(GpioChip, MotorPatternsReachTheLinesOnTime) {
  if (chip_name() == nullptr) {
    GTEST_SKIP() << "no GPIO chip here: run in the system-test VM (tests/vm/run_device_vm.sh)";
  }
  KernelLog log;
  ASSERT_TRUE(log.ok());
  const HapticParams params = recorder_params();
  std::vector<std::int64_t> cue_ns;
  std::vector<std::int64_t> delays_ns;
  {
    GpiodMotorLines lines(params);
    ASSERT_EQ(lines.fitted(), kLeftMotor | kCentreMotor | kRightMotor);
    HapticPlayer player(params, PulseRange{1.0, 1.69}, lines, [](std::string_view) {});
    player.start();
    CueEvent e;
    e.side = Side::kRight;
    e.distance_m = 1.69;
    const auto send = [&](Cue c) {
      e.cue = c;
      cue_ns.push_back(monotonic_ns());
      player.on_cue(e, cue_ns.back());
    };
    // Each cue once the one before has shown on the lines: the warning's third pulse over
    // (0.7 s before a fourth), the danger's rise, the fault's third buzz over (0.78 s
    // before its next round).
    send(Cue::kWarning);
    EXPECT_TRUE(log.wait_for([&](const auto& seen) {
      return count_edges(seen, 2, 0, cue_ns[0]) >= 3;
    })) << "the warning's pulses";
    send(Cue::kDanger);
    EXPECT_TRUE(log.wait_for([&](const auto& seen) {
      return count_edges(seen, 2, 1, cue_ns[1]) >= 1;
    })) << "the danger";
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    send(Cue::kFault);
    EXPECT_TRUE(log.wait_for([&](const auto& seen) {
      return count_edges(seen, 0, 0, cue_ns[2]) >= 3;
    })) << "the fault's buzzes";
    send(Cue::kNone);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    player.stop();
    const LatencySummary s = player.latency();
    std::printf("player's own measure, cue to line set: median %.3f ms, p99 %.3f ms (%llu)\n",
                s.median_ms, s.p99_ms, static_cast<unsigned long long>(s.count));
  }
  const std::vector<Edge> edges = log.edges();
  ASSERT_FALSE(edges.empty());
  for (const Edge& e : edges) {
    std::printf("line %u = %d at +%.1f ms\n", e.line, e.value,
                static_cast<double>(e.t_ns - cue_ns[0]) / 1e6);
  }
  ASSERT_EQ(cue_ns.size(), 4u);
  const auto rising = [&](unsigned line, std::int64_t from, std::int64_t to) {
    std::vector<std::int64_t> t;
    for (const Edge& e : edges) {
      if (e.line == line && e.value == 1 && e.t_ns >= from && e.t_ns < to) {
        t.push_back(e.t_ns);
      }
    }
    return t;
  };
  // Edge k of a rhythm of `period` begun by the cue at from: at k periods, or a little late.
  const auto expect_rhythm = [](const std::vector<std::int64_t>& t, std::int64_t from,
                                std::int64_t period, const char* what) {
    for (std::size_t k = 0; k < t.size(); ++k) {
      const std::int64_t due = from + static_cast<std::int64_t>(k) * period;
      EXPECT_GE(t[k], due) << what << " " << k << " early";
      EXPECT_LT(t[k], due + kLateNs) << what << " " << k;
    }
  };
  // Warning at 1.69 m on the right: the right motor pulses every 0.8 s (0, 0.8, 1.6 s).
  const auto warning = rising(2, cue_ns[0], cue_ns[1]);
  ASSERT_EQ(warning.size(), 3u);
  expect_rhythm(warning, cue_ns[0], 800 * kMs, "warning pulse");
  EXPECT_TRUE(rising(0, cue_ns[0], cue_ns[2]).empty()) << "nothing on the left";
  // The fault: three buzzes on every motor, 160 ms apart.
  const auto fault = rising(0, cue_ns[2], cue_ns[3]);
  ASSERT_GE(fault.size(), 3u);
  expect_rhythm(std::vector<std::int64_t>(fault.begin(), fault.begin() + 3), cue_ns[2], 160 * kMs,
                "fault buzz");
  EXPECT_EQ(rising(1, cue_ns[2], cue_ns[3]).size(), fault.size());
  // Every line ends low.
  for (unsigned line = 0; line < 3; ++line) {
    int last = 0;
    for (const Edge& e : edges) {
      last = e.line == line ? e.value : last;
    }
    EXPECT_EQ(last, 0) << "line " << line;
  }
  // The delay from each cue to its first edge on the line, by the kernel's own clock.
  for (std::size_t c = 0; c < 3; ++c) {
    const unsigned line = c == 2 ? 0 : 2;
    const auto first = rising(line, cue_ns[c], cue_ns[c + 1]);
    if (c == 1 && first.empty()) {
      continue;  // the danger came while a warning pulse already ran the motor
    }
    ASSERT_FALSE(first.empty()) << "cue " << c;
    delays_ns.push_back(first[0] - cue_ns[c]);
  }
  std::sort(delays_ns.begin(), delays_ns.end());
  std::printf("cue to first motor edge (kernel time): min %.3f ms, max %.3f ms over %zu cues\n",
              static_cast<double>(delays_ns.front()) / 1e6,
              static_cast<double>(delays_ns.back()) / 1e6, delays_ns.size());
  EXPECT_LT(delays_ns.back(), kLateNs);
}

// From the hazard report in to the motor's edge, by the kernel's clock, over many changes:
// the alert stage decides on every report (1 of 1, no hold), so each report changes the
// cue, danger and safe in turn, at uneven times so that they fall at every phase of the
// player's sleep.
TEST(GpioChip, ReportToFirstMotorEdge) {
  if (chip_name() == nullptr) {
    GTEST_SKIP() << "no GPIO chip here: run in the system-test VM (tests/vm/run_device_vm.sh)";
  }
  KernelLog log;
  ASSERT_TRUE(log.ok());
  const HapticParams params = recorder_params();
  ArbiterParams every_report;
  every_report.confirm_k = every_report.confirm_n = every_report.release_m = 1;
  every_report.hold_s = 0.0;
  Logger logger(LogLevel::kError);
  constexpr int kReports = 100;
  std::vector<std::int64_t> report_ns;
  {
    GpiodMotorLines lines(params);
    HapticPlayer player(params, PulseRange{1.0, 1.69}, lines, [](std::string_view) {});
    AlertStage alerts(every_report, logger, nullptr, nullptr, {&player});
    player.start();
    HazardReport report;
    report.valid_depth_share = 0.9;
    report.dropoff.distance_m = 0.6;
    report.dropoff.side = Side::kCentre;
    for (int i = 0; i < kReports; ++i) {
      report.dropoff.state = i % 2 == 0 ? DropOffState::kDanger : DropOffState::kSafe;
      ++report.frame_index;
      report_ns.push_back(monotonic_ns());
      report.t_ns = report.t_mono_ns = report_ns.back();
      alerts.on_report(report);
      // The next report only once this one reached the line, so that on a slow or loaded
      // VM each edge is still its own report's; then after an uneven pause.
      const int wanted = i % 2 == 0 ? 1 : 0;  // the danger runs the centre motor; safe stops it
      if (!log.wait_for([&](const std::vector<Edge>& seen) {
            return std::any_of(seen.rbegin(), seen.rend(), [&](const Edge& e) {
              return e.line == 1 && e.value == wanted && e.t_ns >= report_ns.back();
            });
          })) {
        ADD_FAILURE() << "report " << i << " never reached the line";
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(60 + (i * 37) % 90));
    }
    EXPECT_EQ(alerts.cue_changes(), static_cast<std::uint64_t>(kReports));
    player.stop();
  }
  const std::vector<Edge> edges = log.edges();
  std::vector<double> delays_ms;
  for (std::size_t r = 0; r < report_ns.size(); ++r) {
    const int wanted = r % 2 == 0 ? 1 : 0;  // the danger runs the centre motor; safe stops it
    const std::int64_t next =
        r + 1 < report_ns.size() ? report_ns[r + 1] : std::numeric_limits<std::int64_t>::max();
    const auto edge = std::find_if(edges.begin(), edges.end(), [&](const Edge& e) {
      return e.line == 1 && e.value == wanted && e.t_ns >= report_ns[r] && e.t_ns < next;
    });
    ASSERT_NE(edge, edges.end()) << "report " << r << " never reached the line before the next";
    delays_ms.push_back(static_cast<double>(edge->t_ns - report_ns[r]) / 1e6);
  }
  std::sort(delays_ms.begin(), delays_ms.end());
  const std::size_t p99 = std::min(delays_ms.size() - 1, (99 * delays_ms.size() + 99) / 100 - 1);
  std::printf(
      "report to first motor edge (kernel time): median %.3f ms, p99 %.3f ms, max %.3f ms over "
      "%zu cues\n",
      delays_ms[delays_ms.size() / 2], delays_ms[p99], delays_ms.back(), delays_ms.size());
  EXPECT_LT(delays_ms[p99], static_cast<double>(kLateNs) / 1e6);
}

TEST(GpioChip, AServiceThatCrashesLeavesNoMotorRunning) {
  if (chip_name() == nullptr) {
    GTEST_SKIP() << "no GPIO chip here: run in the system-test VM (tests/vm/run_device_vm.sh)";
  }
  KernelLog log;
  ASSERT_TRUE(log.ok());
  // A child process that takes the lines, runs every motor and aborts. (Not a gtest death
  // test: those capture output into /tmp, which the VM's guest cannot write.)
  const pid_t child = fork();
  if (child == 0) {
    GpiodMotorLines lines(recorder_params());
    lines.set(kLeftMotor | kCentreMotor | kRightMotor);
    std::abort();
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGABRT) << "status " << status;
  const std::vector<Edge> edges = log.edges();
  for (unsigned line = 0; line < 3; ++line) {
    int last = -1;
    bool ran = false;
    for (const Edge& e : edges) {
      if (e.line == line) {
        last = e.value;
        ran = ran || e.value == 1;
      }
    }
    EXPECT_TRUE(ran) << "line " << line << " was never on";
    EXPECT_EQ(last, 0) << "line " << line << " left on by the crash";
  }
}

TEST(GpioChip, ALineHeldByAnotherProgramIsAClearStartupError) {
  if (chip_name() == nullptr) {
    GTEST_SKIP() << "no GPIO chip here: run in the system-test VM (tests/vm/run_device_vm.sh)";
  }
  gpiod_chip* chip = gpiod_chip_open_lookup(chip_name());
  ASSERT_NE(chip, nullptr);
  gpiod_line* line = gpiod_chip_get_line(chip, 1);
  ASSERT_EQ(gpiod_line_request_output(line, "other-program", 0), 0);
  try {
    GpiodMotorLines lines(recorder_params());
    FAIL() << "took a line another program holds";
  } catch (const GpioError& e) {
    EXPECT_NE(std::string(e.what()).find("line 1 (centre motor): cannot request it: held by "
                                         "other-program"),
              std::string::npos)
        << e.what();
  }
  gpiod_line_release(line);
  gpiod_chip_close(chip);
  // Once released, the service takes it.
  EXPECT_NO_THROW(GpiodMotorLines{recorder_params()});
}

}  // namespace
}  // namespace stepguard::gpio_chip_test
