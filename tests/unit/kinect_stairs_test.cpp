// Real depth of a real staircase: the two Kinect v2 frames of
// ../shared/data/real/kinect2-stairs (README.txt there: 512x424 depth in millimetres,
// fx = fy = 365.31 px, cx 254.69, cy 208.55, the IMU's attitude beside each frame), each
// written as a TUM RGB-D sequence of 30 identical frames and replayed as the service replays a
// depth camera: TumRgbdSource, the threaded StereoPipeline, and the arbiter the alert stage
// runs on its reports. Frame 0001 looks at an ascending model staircase from about 0.5 m
// before it, the camera 0.58 m above the floor and 27 degrees down; frame 0000 looks 76
// degrees down from 0.97 m with a foot on the first step.
//
// What the depth shows (the figures this test holds the model to): at frame 0001's mount,
// risers' feet at 0.54, 0.83, 1.11, 1.39 and 1.68 m and treads 0.09, 0.18, 0.27, 0.36 and
// 0.45 m up: five risers of 9 cm (8.5 to 10) and treads of 28 cm. The README's labels, the
// authors' own algorithm's, list four steps of 10.4 to 11.2 cm; their vertical distances
// (0.490, 0.398, 0.300, 0.213 m from a camera 0.58 m up) make the same four 9.0 to 9.8 cm
// apart, and the fifth riser, at the top of the view, with 4 cm of the top tread behind it,
// is a step too. So: up, four or five steps, risers 8 to 11 cm.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "alerts/arbiter.h"
#include "daemon/configured_source.h"
#include "daemon/service.h"
#include "drivers/tum_rgbd_source.h"
#include "pipeline/runtime/report_sink.h"
#include "pipeline/runtime/stereo_pipeline.h"
#include "support/test_paths.h"

namespace stepguard::kinect_stairs_test {
namespace {

namespace fs = std::filesystem;

const fs::path kKinectData = fs::path(STEPGUARD_SHARED_DATA_DIR) / "real" / "kinect2-stairs";

// One of the frames as a TUM RGB-D sequence of `frames` copies at 30 Hz, in 5000 units per
// metre (TUM's, and what stepguard-scenegen --tum-rgbd writes), in a folder of the test's
// own that goes with the object.
class KinectSequence {
 public:
  explicit KinectSequence(const std::string& frame, int frames = 30)
      : dir_(fs::temp_directory_path() /
             ("stepguard-kinect-" + frame + "-" + std::to_string(::getpid()))) {
    const cv::Mat millimetres =
        cv::imread((kKinectData / (frame + "_depth.png")).string(), cv::IMREAD_UNCHANGED);
    if (millimetres.type() != CV_16UC1 || millimetres.size() != cv::Size(512, 424)) {
      throw std::runtime_error("no 512x424 16-bit depth in " + kKinectData.string());
    }
    cv::Mat units;
    millimetres.convertTo(units, CV_16UC1, 5.0);  // 4.5 m at most: 22500 fits
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "depth");
    std::ofstream index(dir_ / "depth.txt");
    index << "# depth maps\n# timestamp filename\n";
    for (int i = 0; i < frames; ++i) {
      char stamp[32];
      std::snprintf(stamp, sizeof stamp, "%d.%06d", 1523626000 + i / 30, (i % 30) * 33333);
      index << stamp << " depth/" << stamp << ".png\n";
      cv::imwrite((dir_ / "depth" / (std::string(stamp) + ".png")).string(), units);
    }
  }
  ~KinectSequence() { fs::remove_all(dir_); }
  KinectSequence(const KinectSequence&) = delete;
  KinectSequence& operator=(const KinectSequence&) = delete;

  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

// The service's config for the sequence: the depth camera's intrinsics, the mount from the
// README (camera height over the floor, the IMU's pitch as the tilt and its roll), every
// other key at its shipped default.
Config kinect_config(const KinectSequence& sequence, double height_m, double tilt_deg,
                     double roll_deg) {
  Config config;
  config.source.type = SourceType::kTumRgbd;
  config.source.path = sequence.dir().string();
  config.source.realtime = false;
  config.depth.width_px = 512;
  config.depth.height_px = 424;
  config.depth.focal_px = 365.31;
  config.depth.cx_px = 254.69;
  config.depth.cy_px = 208.55;
  config.depth.units_per_m = 5000.0;
  config.mount.camera_height_m = height_m;
  config.mount.tilt_deg = tilt_deg;
  config.mount.roll_deg = roll_deg;
  return config;
}

class KeepReports : public ReportSink {
 public:
  void on_report(const HazardReport& report) override { reports.push_back(report); }
  std::vector<HazardReport> reports;
};

struct Replayed {
  std::vector<HazardReport> reports;
  std::vector<CueEvent> cues;  // the arbiter's changes of cue
};

Replayed replay(const Config& config) {
  TumRgbdSource source(config.source.path, config.depth, config.recording,
                       ReplayOptions{false, false, 0});
  KeepReports sink;
  StereoPipeline pipeline(source, sink, pipeline_params(config, configured_calibration(config)));
  pipeline.start();
  pipeline.wait();
  Replayed out;
  out.reports = sink.reports;
  Arbiter arbiter(config.arbiter);
  for (const HazardReport& r : out.reports) {
    if (const auto event = arbiter.update(r, r.t_mono_ns)) {
      out.cues.push_back(*event);
    }
  }
  return out;
}

bool drop_cue(DropOffState state) {
  return state == DropOffState::kDanger || state == DropOffState::kWarning;
}

// Prints the figures the test holds (ctest -V, or the binary with --gtest_filter).
void print(const char* name, const Replayed& r) {
  int modelled = 0, drops = 0;
  for (const HazardReport& report : r.reports) {
    modelled += report.staircase.t_ns != 0;
    drops += drop_cue(report.dropoff.state);
  }
  const HazardReport& last = r.reports.back();
  const StaircaseModel& m = last.staircase;
  std::printf(
      "  %s: stairs %s, %d steps, riser %.3f m, tread %.3f m, width %.2f m, first step at "
      "%.2f m, yaw %.1f deg (%d of %zu frames modelled); ground %s at %.3f m, %.2f deg, roll "
      "%.2f deg; drop-off danger or warning in %d of %zu frames (last: %s)\n",
      name, std::string(to_string(m.direction)).c_str(), m.steps, m.riser_m, m.tread_m, m.width_m,
      m.distance_m, m.yaw_deg, modelled, r.reports.size(),
      std::string(to_string(last.ground.state)).c_str(), last.ground.mount.camera_height_m,
      last.ground.mount.tilt_deg, last.ground.mount.roll_deg, drops, r.reports.size(),
      std::string(to_string(last.dropoff.state)).c_str());
  for (const CueEvent& e : r.cues) {
    std::printf("    cue %s%s%s, %d steps, at %.2f m (frame %llu)\n",
                std::string(to_string(e.cue)).c_str(), e.cue == Cue::kStairs ? " " : "",
                e.cue == Cue::kStairs ? std::string(to_string(e.stairs)).c_str() : "", e.steps,
                e.distance_m, static_cast<unsigned long long>(e.frame_index));
  }
}

// Frame 0001: an ascending flight ahead. The pipeline used to warn of a drop-off at 1.55 m
// (the floor beside the flight, 0.7 to 1.2 m off the path, read 4 to 7 cm low by the
// Kinect) and to model no stairs, or stairs with every other step (17 cm risers, 56 cm
// treads) and the lab's shelves at the top (3 m wide, turned 70 degrees).
TEST(KinectStairs, AnAscendingFlightAheadIsStairsUpAndNoDrop) {
  const KinectSequence sequence("0001");
  const Replayed r = replay(kinect_config(sequence, 0.58, 26.96, 0.12));
  print("0001", r);
  ASSERT_EQ(r.reports.size(), 30U);
  int modelled = 0;
  for (const HazardReport& report : r.reports) {
    SCOPED_TRACE(::testing::Message() << "frame " << report.frame_index);
    EXPECT_FALSE(drop_cue(report.dropoff.state))
        << to_string(report.dropoff.state) << " at " << report.dropoff.distance_m << " m";
    const StaircaseModel& m = report.staircase;
    if (m.t_ns == 0) {
      continue;  // not modelled yet (every second frame, from the first)
    }
    ++modelled;
    ASSERT_EQ(m.direction, StairDirection::kUp);
    EXPECT_GE(m.steps, 4);
    EXPECT_LE(m.steps, 5);
    EXPECT_GE(m.riser_m, 0.08);
    EXPECT_LE(m.riser_m, 0.11);
    EXPECT_GE(m.tread_m, 0.26);
    EXPECT_LE(m.tread_m, 0.29);
    EXPECT_GE(m.distance_m, 0.45);
    EXPECT_LE(m.distance_m, 0.60);
  }
  EXPECT_GE(modelled, 25);
  // The user is told "stairs up", and never of a drop.
  bool stairs_up = false;
  for (const CueEvent& e : r.cues) {
    EXPECT_NE(e.cue, Cue::kWarning);
    EXPECT_NE(e.cue, Cue::kDanger);
    stairs_up |= e.cue == Cue::kStairs && e.stairs == StairDirection::kUp;
  }
  EXPECT_TRUE(stairs_up);
}

// Frame 0000: looking 76 degrees down from 0.97 m, a foot on the first step (8.5 cm up) and
// the second (18 cm) ahead. No drop: the floor and the steps are all at or above it. At this
// mount the view holds the floor to 0.9 m only, so the drop-off bands are set within it
// (the shipped 1.0 and 1.69 m are beyond the view, and the service refuses them for this
// mount, naming the keys).
TEST(KinectStairs, AFootOnTheFirstStepLookingDownIsNoDrop) {
  const KinectSequence sequence("0000");
  Config config = kinect_config(sequence, 0.97, 76.39, 16.88);
  config.dropoff.danger_distance_m = 0.5;
  config.dropoff.warning_distance_m = 0.85;
  const Replayed r = replay(config);
  print("0000", r);
  ASSERT_EQ(r.reports.size(), 30U);
  for (const HazardReport& report : r.reports) {
    SCOPED_TRACE(::testing::Message() << "frame " << report.frame_index);
    EXPECT_FALSE(drop_cue(report.dropoff.state)) << to_string(report.dropoff.state);
    const StaircaseModel& m = report.staircase;
    if (m.t_ns != 0) {
      // The flight goes up from the foot, never down.
      EXPECT_EQ(m.direction, StairDirection::kUp);
      EXPECT_GE(m.steps, 2);
      EXPECT_GE(m.riser_m, 0.07);
      EXPECT_LE(m.riser_m, 0.11);
    }
  }
  for (const CueEvent& e : r.cues) {
    EXPECT_NE(e.cue, Cue::kWarning);
    EXPECT_NE(e.cue, Cue::kDanger);
    EXPECT_FALSE(e.cue == Cue::kStairs && e.stairs == StairDirection::kDown);
  }
}

}  // namespace
}  // namespace stepguard::kinect_stairs_test
