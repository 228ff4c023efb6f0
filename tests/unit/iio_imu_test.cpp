// The IIO IMU on sysfs-shaped trees the tests build: scan types and record layout as the
// kernel's ABI defines them, a buffered device read through its character device (a file
// of records here), a polled one through its _raw files, and the errors a device that
// lacks a channel, or is not there, gives.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "alerts/haptic_player.h"
#include "config/imu_axes.h"
#include "daemon/alert_stage.h"
#include "drivers/device_error.h"
#include "drivers/iio_imu.h"
#include "drivers/iio_scan.h"
#include "drivers/imu_frame_source.h"
#include "drivers/imu_stream.h"
#include "pipeline/runtime/clock.h"
#include "recorded_lines.h"

namespace stepguard::iio_imu_test {
namespace {

namespace fs = std::filesystem;

TEST(IioScan, TypesParseAsTheAbiWritesThem) {
  const auto s16 = parse_iio_scan_type("le:s16/16>>0\n");
  ASSERT_TRUE(s16.has_value());
  EXPECT_FALSE(s16->big_endian);
  EXPECT_TRUE(s16->is_signed);
  EXPECT_EQ(s16->real_bits, 16);
  EXPECT_EQ(s16->storage_bits, 16);
  const auto be12 = parse_iio_scan_type("be:u12/16>>4");
  ASSERT_TRUE(be12.has_value());
  EXPECT_TRUE(be12->big_endian);
  EXPECT_FALSE(be12->is_signed);
  EXPECT_EQ(be12->shift, 4);
  const auto repeated = parse_iio_scan_type("le:s16/16X3>>0");
  ASSERT_TRUE(repeated.has_value());
  EXPECT_EQ(repeated->repeat, 3);
  for (const char* bad : {"", "xe:s16/16>>0", "le:s16/12>>0", "le:s20/16>>0", "le:s12/16>>8",
                          "le:s16/16", "le:s16/16>>0 junk"}) {
    EXPECT_FALSE(parse_iio_scan_type(bad).has_value()) << bad;
  }
}

TEST(IioScan, ChannelsArePlacedOnTheirOwnAlignmentAndValuesSignExtend) {
  // Six 16-bit axes then a 64-bit timestamp: the timestamp moves to offset 16 (the
  // kernel aligns each element to its size), the record is 24 bytes.
  std::vector<IioScanChannel> channels;
  const char* names[] = {"in_timestamp", "in_accel_x",   "in_accel_y",  "in_accel_z",
                         "in_anglvel_x", "in_anglvel_y", "in_anglvel_z"};
  for (int i = 0; i < 7; ++i) {
    IioScanChannel c;
    c.name = names[i];
    c.index = i == 0 ? 6 : i - 1;
    c.type = *parse_iio_scan_type(i == 0 ? "le:s64/64>>0" : "le:s16/16>>0");
    channels.push_back(c);
  }
  EXPECT_EQ(layout_iio_scan(channels), 24U);
  EXPECT_EQ(channels.front().name, "in_accel_x");
  EXPECT_EQ(channels.back().name, "in_timestamp");
  EXPECT_EQ(channels.back().offset, 16U);
  std::vector<std::uint8_t> record(24, 0);
  record[0] = 0xFE;  // -2, little endian
  record[1] = 0xFF;
  const std::int64_t t = 1'234'567'890'123;
  std::memcpy(record.data() + 16, &t, 8);
  EXPECT_EQ(iio_channel_value(record, channels[0]), -2);
  EXPECT_EQ(iio_channel_value(record, channels.back()), t);

  IioScanChannel be;
  be.type = *parse_iio_scan_type("be:s12/16>>4");
  const std::vector<std::uint8_t> word = {0x80, 0x10};  // 0x801 >> 4 of 0x8010: -2047
  EXPECT_EQ(iio_channel_value(word, be), -2047);
}

// A device directory as the kernel shows it, with a file of records as its buffer.
class IioTree : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("stepguard-iio-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    dir_ = root_ / "sys" / "iio:device3";
    fs::create_directories(dir_);
    fs::create_directories(root_ / "dev");
    write("name", "bmi160");
    const char* axes = "xyz";
    for (int i = 0; i < 3; ++i) {
      write(std::string("in_accel_") + axes[i] + "_raw", std::to_string(100 * (i + 1)));
      write(std::string("in_anglvel_") + axes[i] + "_raw", std::to_string(-10 * (i + 1)));
    }
    write("in_accel_scale", "0.000598");       // +-2 g on 16 bits, m/s^2 per count
    write("in_anglvel_scale", "0.001064724");  // +-2000 deg/s, rad/s per count
    write("in_anglvel_z_offset", "5");
  }
  void TearDown() override { fs::remove_all(root_); }

  void write(const std::string& file, const std::string& text) {
    fs::create_directories((dir_ / file).parent_path());
    std::ofstream(dir_ / file) << text << '\n';
  }
  void make_buffered(const std::vector<std::vector<std::int16_t>>& axes_per_sample,
                     const std::vector<std::int64_t>& t_ns) {
    const char* names[] = {"accel_x", "accel_y", "accel_z", "anglvel_x", "anglvel_y", "anglvel_z"};
    for (int i = 0; i < 6; ++i) {
      write(std::string("scan_elements/in_") + names[i] + "_en", "0");
      write(std::string("scan_elements/in_") + names[i] + "_index", std::to_string(i));
      write(std::string("scan_elements/in_") + names[i] + "_type", "le:s16/16>>0");
    }
    write("scan_elements/in_timestamp_en", "0");
    write("scan_elements/in_timestamp_index", "6");
    write("scan_elements/in_timestamp_type", "le:s64/64>>0");
    write("buffer/enable", "0");
    write("buffer/length", "2");
    write("current_timestamp_clock", "realtime");
    std::ofstream dev(root_ / "dev" / "iio:device3", std::ios::binary);
    for (std::size_t s = 0; s < t_ns.size(); ++s) {
      std::uint8_t record[24] = {};
      std::memcpy(record, axes_per_sample[s].data(), 12);
      std::memcpy(record + 16, &t_ns[s], 8);
      dev.write(reinterpret_cast<const char*>(record), 24);
    }
  }
  IioRoots roots() const { return {(root_ / "sys").string(), (root_ / "dev").string()}; }
  std::string read(const std::string& file) const {
    std::ifstream in(dir_ / file);
    std::string text;
    std::getline(in, text);
    return text;
  }

  fs::path root_;
  fs::path dir_;
};

TEST_F(IioTree, BufferedSamplesAreScaledAndCarryTheDriversTimestamps) {
  make_buffered({{1000, -1000, 16384, 0, 10, -5}, {0, 0, 16400, 94, 0, 0}},
                {5'000'000'000, 5'005'000'000});
  ImuParams params;
  params.device = "bmi160";
  params.rate_hz = 200;
  IioImu imu(params, roots());
  ASSERT_TRUE(imu.buffered());
  EXPECT_EQ(imu.name(), "bmi160");
  // The device is set up as the IIO ABI asks: channels on, monotonic clock, buffer on.
  EXPECT_EQ(read("scan_elements/in_accel_x_en"), "1");
  EXPECT_EQ(read("scan_elements/in_timestamp_en"), "1");
  EXPECT_EQ(read("current_timestamp_clock"), "monotonic");
  EXPECT_EQ(read("buffer/enable"), "1");

  ImuSample sample;
  ASSERT_TRUE(imu.read(sample, 100));
  EXPECT_EQ(sample.t_ns, 5'000'000'000);
  EXPECT_NEAR(sample.accel_m_s2[0], 1000 * 0.000598, 1e-9);
  EXPECT_NEAR(sample.accel_m_s2[1], -1000 * 0.000598, 1e-9);
  EXPECT_NEAR(sample.accel_m_s2[2], 16384 * 0.000598, 1e-9);  // 1 g, about 9.8
  EXPECT_NEAR(sample.gyro_rad_s[1], 10 * 0.001064724, 1e-12);
  EXPECT_NEAR(sample.gyro_rad_s[2], (-5 + 5) * 0.001064724, 1e-12);  // the axis offset
  ASSERT_TRUE(imu.read(sample, 100));
  EXPECT_EQ(sample.t_ns, 5'005'000'000);
  EXPECT_NEAR(sample.gyro_rad_s[0], 94 * 0.001064724, 1e-12);
  // The buffer has nothing more: the device is gone, a loss (the service's IMU fault).
  try {
    imu.read(sample, 100);
    FAIL() << "read past the last record";
  } catch (const DeviceError& e) {
    EXPECT_TRUE(e.lost());
    EXPECT_NE(std::string(e.what()).find("iio:device3 (bmi160)"), std::string::npos) << e.what();
  }
}

TEST_F(IioTree, WithoutABufferTheRawFilesArePolledAtTheRate) {
  ImuParams params;
  params.device = "iio:device3";
  params.rate_hz = 100;
  IioImu imu(params, roots());
  EXPECT_FALSE(imu.buffered());
  ImuSample first;
  ImuSample second;
  ASSERT_TRUE(imu.read(first, 100));
  ASSERT_TRUE(imu.read(second, 100));
  EXPECT_NEAR(first.accel_m_s2[2], 300 * 0.000598, 1e-9);
  EXPECT_NEAR(first.gyro_rad_s[0], -10 * 0.001064724, 1e-12);
  EXPECT_NEAR(first.gyro_rad_s[2], (-30 + 5) * 0.001064724, 1e-12);
  EXPECT_GE(second.t_ns - first.t_ns, 9'000'000);  // 100 Hz
  write("in_accel_x_raw", "-7");                   // a new reading, as the driver updates the file
  ASSERT_TRUE(imu.read(second, 100));
  EXPECT_NEAR(second.accel_m_s2[0], -7 * 0.000598, 1e-9);
}

TEST_F(IioTree, AMissingChannelOrDeviceIsNamed) {
  fs::remove(dir_ / "in_anglvel_y_raw");
  ImuParams params;
  params.device = "bmi160";
  try {
    IioImu imu(params, roots());
    FAIL() << "an IMU without a gyroscope y axis was accepted";
  } catch (const DeviceError& e) {
    EXPECT_FALSE(e.lost());
    EXPECT_NE(std::string(e.what()).find("no in_anglvel_y_raw"), std::string::npos) << e.what();
  }
  params.device = "mpu6050";
  try {
    IioImu imu(params, roots());
    FAIL() << "found a device that is not there";
  } catch (const DeviceError& e) {
    EXPECT_TRUE(e.lost());
    EXPECT_NE(std::string(e.what()).find("no IIO device named 'mpu6050'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("there: bmi160"), std::string::npos) << e.what();
  }
}

TEST_F(IioTree, AStreamReportsALossOnceAndReopensTheDevice) {
  make_buffered({{1, 2, 3, 4, 5, 6}, {7, 8, 9, 10, 11, 12}}, {1'000, 2'000});
  ImuParams params;
  params.device = "bmi160";
  std::mutex mutex;
  std::vector<bool> events;  // true: lost
  ImuStream stream(
      params,
      [&](bool lost, const std::string& why) {
        std::printf("imu %s: %s\n", lost ? "lost" : "back", why.c_str());
        std::lock_guard lock(mutex);
        events.push_back(lost);
      },
      roots());
  // The file of records ends like a device that went away; the stream reopens it (the
  // file is still there) and reads the records again.
  std::vector<std::int64_t> stamps;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (stamps.size() < 4 && std::chrono::steady_clock::now() < deadline) {
    ImuSample sample;
    if (stream.pop(sample)) {
      stamps.push_back(sample.t_ns);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  EXPECT_EQ(stamps, (std::vector<std::int64_t>{1'000, 2'000, 1'000, 2'000}));
  std::lock_guard lock(mutex);
  ASSERT_GE(events.size(), 2U);
  EXPECT_TRUE(events[0]);
  EXPECT_FALSE(events[1]);
  EXPECT_GE(stream.losses(), 1U);
  EXPECT_EQ(stream.dropped(), 0U);
}

// Records when the alert stage tells the IMU's notice (on its thread: here the test's),
// and passes everything on to the motors.
class CountingOutput : public CueOutput {
 public:
  explicit CountingOutput(CueOutput& motors) : motors_(motors) {}
  void on_cue(const CueEvent& event, std::int64_t now_mono_ns) override {
    motors_.on_cue(event, now_mono_ns);
  }
  void on_hazard(double distance_m, Side side) override { motors_.on_hazard(distance_m, side); }
  void on_notice(Notice notice, std::int64_t now_mono_ns) override {
    if (notice == Notice::kImuLost) {
      imu_notice_ns.push_back(now_mono_ns);
    }
    motors_.on_notice(notice, now_mono_ns);
  }
  std::vector<std::int64_t> imu_notice_ns;

 private:
  CueOutput& motors_;
};

// The IMU's loss reaches the user: the stream's event, through the alert stage (as the
// service wires it), is felt as the IMU notice's rhythm on the motors, and its return ends
// the repeats.
TEST_F(IioTree, AnImuThatGoesIsFeltOnTheMotorsUntilItComesBack) {
  make_buffered({{1, 2, 3, 4, 5, 6}}, {1'000});
  ImuParams params;
  params.device = "bmi160";
  ArbiterParams arbiter;
  arbiter.notice_repeat_s = 2.0;
  Logger logger(LogLevel::kError);
  testing::RecordedLines lines;
  HapticPlayer motors(HapticParams{}, PulseRange{}, lines, [](std::string_view) {});
  CountingOutput told(motors);
  AlertStage alerts(arbiter, logger, nullptr, nullptr, {&told});
  std::atomic<int> losses{0}, returns{0};
  // Each step waits for what the one before should bring (or 30 s): a slow or loaded
  // machine takes longer, and the same happens.
  const auto eventually = [](auto&& done) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!done() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  };
  motors.start();
  {
    ImuStream stream(
        params,
        [&](bool lost, const std::string&) {
          alerts.set_device_lost(Notice::kImuLost, lost);
          ++(lost ? losses : returns);
        },
        roots());
    // Its one record read, the device goes for good: the file ends and the tree is gone.
    fs::remove_all(root_ / "sys");
    // The cameras still see a safe floor, a frame every 30 ms, until the notice was told
    // at once and again 2 s on; then both are felt in full.
    HazardReport report;
    report.dropoff.state = DropOffState::kSafe;
    report.valid_depth_share = 0.9;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (told.imu_notice_ns.size() < 2 && std::chrono::steady_clock::now() < deadline) {
      ++report.frame_index;
      report.t_ns = report.t_mono_ns = monotonic_ns();
      alerts.on_report(report);
      ImuSample sample;
      while (stream.pop(sample)) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
    EXPECT_EQ(alerts.cue(), Cue::kNone) << "a safe floor is still told as one";
    eventually([&] { return motors.notices_felt() >= 2; });
    // Back: the stream reopens it within its 2 s backoff.
    SetUp();
    make_buffered({{1, 2, 3, 4, 5, 6}}, {1'000});
    eventually([&] { return returns.load() > 0; });
  }
  motors.stop();
  EXPECT_GE(losses.load(), 1);
  EXPECT_GE(returns.load(), 1);
  ASSERT_EQ(told.imu_notice_ns.size(), 2u) << "at once, and again 2 s on";
  // Told again at the first frame 2 s on, however late that frame comes.
  const double again_s = static_cast<double>(told.imu_notice_ns[1] - told.imu_notice_ns[0]) / 1e9;
  EXPECT_GE(again_s, arbiter.notice_repeat_s);
  EXPECT_LT(again_s, arbiter.notice_repeat_s + 1.0);
  EXPECT_EQ(motors.notices_felt(), 2u);
  // Each felt as a 400 ms buzz on both motors, then an 80 ms one. A loaded machine wakes
  // the player late, which moves an edge by up to a few hundred ms, never the order.
  std::lock_guard lock(lines.mutex);
  std::vector<double> buzz_ms;
  for (std::size_t i = 0; i + 1 < lines.edges.size(); ++i) {
    if (lines.edges[i].second == lines.fitted() && lines.edges[i + 1].second == 0) {
      buzz_ms.push_back(static_cast<double>(lines.edges[i + 1].first - lines.edges[i].first) / 1e6);
    }
  }
  ASSERT_EQ(buzz_ms.size(), 4u);
  for (std::size_t i = 0; i < 4; i += 2) {
    EXPECT_NEAR(buzz_ms[i], 400.0, 300.0);
    EXPECT_NEAR(buzz_ms[i + 1], 80.0, 300.0);
    EXPECT_GT(buzz_ms[i], buzz_ms[i + 1]) << "the long buzz first";
  }
}

// Stands in for live cameras (tested against real devices in the VM): a frame every
// 30 ms, stamped with CLOCK_MONOTONIC as a V4L2 driver stamps its buffers.
class ClockedFrames : public FrameSource {
 public:
  bool read(StereoFrame& frame) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    frame.index = index_++;
    frame.t_ns = monotonic_ns();
    return true;
  }
  cv::Size frame_size() const override { return {64, 48}; }

 private:
  std::uint64_t index_ = 0;
};

TEST_F(IioTree, LiveFramesCarryTheGyroscopeUpToTheirCaptureTime) {
  ImuParams params;
  params.device = "bmi160";
  params.rate_hz = 200;
  ImuStream stream(params, {}, roots());
  ClockedFrames cameras;
  // The IMU's x is the camera's z: w_camera = (-w_y, -w_z, w_x) of the IMU's.
  ImuFrameSource source(cameras, stream, parse_camera_axes("-y,-z,x", nullptr).value());
  const double count = 0.001064724;  // rad/s per count
  const cv::Vec3d expected(20 * count, 25 * count, -10 * count);
  StereoFrame frame;
  std::int64_t previous_end = -1;
  std::uint64_t previous_epoch = 0;
  int with_gyro = 0;
  // Frames until 8 carried the gyroscope (a slow or loaded machine starts the IMU's
  // thread late, and may stall it: the frames go on).
  for (int i = 0; i < 400 && with_gyro < 8; ++i) {
    ASSERT_TRUE(source.read(frame));
    if (frame.gyro.samples < 2) {
      continue;  // the IMU's thread is still starting, or was held up
    }
    ++with_gyro;
    EXPECT_LE(frame.gyro.end_ns, frame.t_ns) << "a sample after the frame's capture";
    // Within an unbroken run of samples (a stall of the IMU's thread starts a new one).
    if (previous_end >= 0 && frame.gyro.epoch == previous_epoch) {
      EXPECT_EQ(frame.gyro.begin_ns, previous_end) << "frame " << i << " left a hole";
    }
    previous_end = frame.gyro.end_ns;
    previous_epoch = frame.gyro.epoch;
    const cv::Vec3d rate = frame.gyro.mean_rate_rad_s();
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(rate[k], expected[k], 1e-9) << "frame " << i << " axis " << k;
    }
  }
  EXPECT_GE(with_gyro, 8);
  EXPECT_EQ(stream.dropped(), 0U);
}

}  // namespace
}  // namespace stepguard::iio_imu_test
