// A generated walk's IMU (tools/scenegen/imu.h) replayed: the gyroscope each frame carries
// turns the rig as the ground truth says it turned, through the recording's own mounting
// rotation. This ties the scene generator's IMU, the EuRoC extrinsics, the replay's
// integration and attitude_rates() to one another.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "drivers/calibration_io.h"
#include "drivers/replay_source.h"
#include "pipeline/geometry/ground_geometry.h"
#include "tests/support/mount_truth.h"
#include "tools/scenegen/imu.h"
#include "tools/scenegen/presets.h"
#include "tools/scenegen/sequence.h"

namespace stepguard::recorded_gyro_test {
namespace {

namespace fs = std::filesystem;
using testing::read_true_mounts;
constexpr double kDegree = std::numbers::pi / 180.0;

struct TempDir {
  std::string pattern = "/tmp/recorded_gyro_test_XXXXXX";
  fs::path path = mkdtemp(pattern.data());
  ~TempDir() { fs::remove_all(path, ec); }
  std::error_code ec;
};

TEST(RecordedGyro, EachFrameTurnsTheRigAsTheGroundTruthSays) {
  const TempDir dir;
  scenegen::Scene scene = scenegen::preset("flat-floor-walking");
  scenegen::set_resolution(scene, 160, 120);
  scene.output.max_frames = 60;  // 3 s: the walk is under way after the first half second
  scenegen::write_sequence(scene, dir.path.string());

  EXPECT_EQ(read_euroc_camera_from_imu((dir.path / "mav0").string()).value(),
            scenegen::model_camera_from_imu());
  ReplaySource replay(dir.path.string(), RecordingParams{}, ReplayOptions{false, false, 0});
  EXPECT_EQ(replay.camera_from_imu(), scenegen::model_camera_from_imu());
  const std::map<std::int64_t, Mount> truth = read_true_mounts(dir.path);
  const cv::Vec3d bias_imu(scene.imu.gyro_bias_dps[0] * kDegree,
                           scene.imu.gyro_bias_dps[1] * kDegree,
                           scene.imu.gyro_bias_dps[2] * kDegree);
  const cv::Vec3d bias = replay.camera_from_imu() * bias_imu;

  StereoFrame frame;
  Mount previous;
  bool first = true;
  double worst_tilt = 0.0, worst_roll = 0.0, largest_turn = 0.0;
  int frames = 0;
  while (replay.read(frame)) {
    const Mount& now = truth.at(frame.t_ns);
    if (first) {
      EXPECT_LT(frame.gyro.samples, 2);  // nothing before the first frame
    } else {
      ASSERT_EQ(frame.gyro.samples, 11) << frame.index;  // 50 ms at 200 Hz, both ends
      EXPECT_EQ(frame.gyro.end_ns, frame.t_ns);
      const AttitudeRates r = attitude_rates(previous, frame.gyro.mean_rate_rad_s() - bias);
      const double span = frame.gyro.span_s();
      worst_tilt =
          std::max(worst_tilt, std::abs(r.tilt_dps * span - (now.tilt_deg - previous.tilt_deg)));
      worst_roll =
          std::max(worst_roll, std::abs(r.roll_dps * span - (now.roll_deg - previous.roll_deg)));
      largest_turn = std::max(largest_turn, std::abs(now.tilt_deg - previous.tilt_deg));
      ++frames;
    }
    previous = now;
    first = false;
  }
  std::printf(
      "%d frames: the gyroscope's turn per frame misses the true one by at most %.3f deg of "
      "tilt and %.3f deg of roll (largest tilt step %.2f deg)\n",
      frames, worst_tilt, worst_roll, largest_turn);
  EXPECT_EQ(frames, 59);
  EXPECT_GT(largest_turn, 1.0);  // the motion is there to be measured
  EXPECT_LT(worst_tilt, 0.08);
  EXPECT_LT(worst_roll, 0.08);
}

}  // namespace
}  // namespace stepguard::recorded_gyro_test
