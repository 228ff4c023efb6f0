// Depth cameras: the conversion of depth to the matcher's disparity, the TUM RGB-D replay,
// and the stages after matching run on a rendered depth camera's frames.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "daemon/configured_source.h"
#include "daemon/service.h"
#include "drivers/recording_error.h"
#include "drivers/tum_index.h"
#include "drivers/tum_rgbd_source.h"
#include "pipeline/runtime/stereo_stages.h"
#include "pipeline/stereo/depth_to_disparity.h"
#include "tools/scenegen/presets.h"
#include "tools/scenegen/render.h"
#include "tools/scenegen/sequence.h"

namespace stepguard::depth_camera_test {
namespace {

namespace fs = std::filesystem;

RectifiedGeometry working_camera(cv::Size size, double fx, double cx, double cy) {
  RectifiedGeometry g;
  g.size = size;
  g.fx_px = g.fy_px = fx;
  g.cx_px = cx;
  g.cy_px = cy;
  g.baseline_m = kDepthCameraBaselineM;
  return g;
}

TEST(DepthToDisparity, ConstantDepthIsEq1Disparity) {
  // 640x480 at 2 m reduced to 160x120: fx 525 / 4 = 131.25, d = fx T / Z = 7.875 px.
  const RectifiedGeometry g = working_camera({160, 120}, 131.25, 79.5, 59.5);
  DepthToDisparity convert({640, 480}, g, 4);
  const cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(10000));  // 5000 per metre
  cv::Mat disparity;
  convert.convert(depth, 5000.0, disparity);
  ASSERT_EQ(disparity.size(), cv::Size(160, 120));
  ASSERT_EQ(disparity.type(), CV_16SC1);
  const auto expected = static_cast<short>(std::lround(16.0 * 131.25 * 0.12 / 2.0));
  EXPECT_EQ(cv::countNonZero(disparity != expected), 0) << "expected " << expected;
  // Millimetres (OpenNI2) give the same disparity.
  const cv::Mat millimetres(480, 640, CV_16UC1, cv::Scalar(2000));
  cv::Mat again;
  convert.convert(millimetres, 1000.0, again);
  EXPECT_EQ(cv::countNonZero(again != disparity), 0);
}

TEST(DepthToDisparity, SparseBlocksAndFarDepthsAreTheMatchersInvalidMarker) {
  const RectifiedGeometry g = working_camera({160, 120}, 131.25, 79.5, 59.5);
  const int min_disparity = 4;  // Z beyond 131.25 * 0.12 / 4 = 3.94 m is out of range
  DepthToDisparity convert({640, 480}, g, min_disparity);
  cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(7500));  // 1.5 m
  // Working pixel (10, 10) is sensor block (40..43, 40..43): 9 of 16 readings kept.
  depth(cv::Rect(40, 40, 4, 4)).setTo(0);
  depth(cv::Rect(40, 40, 3, 3)).setTo(7500);
  // (11, 10): 7 of 16 kept, below half.
  depth(cv::Rect(44, 40, 4, 4)).setTo(0);
  depth(cv::Rect(44, 40, 1, 4)).setTo(7500);
  depth(cv::Rect(45, 40, 3, 1)).setTo(7500);
  // (12, 10): 4.5 m, nearer than nothing the matcher searches.
  depth(cv::Rect(48, 40, 4, 4)).setTo(22500);
  cv::Mat disparity;
  convert.convert(depth, 5000.0, disparity);
  const short invalid = (min_disparity - 1) * 16;
  const auto at_1_5m = static_cast<short>(std::lround(16.0 * 131.25 * 0.12 / 1.5));
  EXPECT_EQ(disparity.at<short>(10, 10), at_1_5m);  // the mean of its readings
  EXPECT_EQ(disparity.at<short>(10, 11), invalid);
  EXPECT_EQ(disparity.at<short>(10, 12), invalid);
  EXPECT_EQ(disparity.at<short>(10, 13), at_1_5m);
}

TEST(DepthToDisparity, ASizeThatIsNoWholeMultipleBinsEverySensorPixelOnce) {
  // 640 to 102 columns: bins of 6 or 7 sensor pixels, each sensor column in the working
  // column holding its centre. A depth ramp along x: each working pixel is eq. 1 of the
  // mean reading of its own bin.
  const double fx = 525.0 * 76 / 480;
  const RectifiedGeometry g = working_camera({102, 76}, fx, 50.5, 37.5);
  DepthToDisparity convert({640, 480}, g, 1);
  cv::Mat depth(480, 640, CV_16UC1);
  for (int x = 0; x < 640; ++x) {
    depth.col(x).setTo(5000 + 37 * x);
  }
  cv::Mat disparity;
  convert.convert(depth, 5000.0, disparity);
  std::vector<double> sum(102, 0.0);
  std::vector<int> n(102, 0);
  for (int i = 0; i < 640; ++i) {
    const int bin = static_cast<int>((i + 0.5) * 102 / 640);
    sum[static_cast<std::size_t>(bin)] += 5000 + 37 * i;
    ++n[static_cast<std::size_t>(bin)];
  }
  for (int x = 0; x < 102; ++x) {
    const auto bin = static_cast<std::size_t>(x);
    ASSERT_TRUE(n[bin] == 6 || n[bin] == 7) << x;
    const double z_m = sum[bin] / n[bin] / 5000.0;
    EXPECT_EQ(disparity.at<short>(30, x), std::lround(16.0 * fx * 0.12 / z_m)) << "column " << x;
  }
  EXPECT_THROW(convert.convert(cv::Mat(240, 320, CV_16UC1, cv::Scalar(0)), 5000.0, disparity),
               std::invalid_argument);
}

TEST(TumIndex, TimestampsAreExactNanoseconds) {
  std::int64_t t = 0;
  ASSERT_TRUE(parse_tum_seconds("1305031102.175304", t));
  EXPECT_EQ(t, 1'305'031'102'175'304'000LL);
  ASSERT_TRUE(parse_tum_seconds("1600000000.033333333", t));
  EXPECT_EQ(t, 1'600'000'000'033'333'333LL);
  ASSERT_TRUE(parse_tum_seconds("12", t));
  EXPECT_EQ(t, 12'000'000'000LL);
  for (const char* bad : {"", "1.", ".5", "1.0000000001", "-1.0", "1e9", "12a.0", "1.2x"}) {
    EXPECT_FALSE(parse_tum_seconds(bad, t)) << bad;
  }
}

TEST(TumIndex, AssociatesEachFrameWithItsNearestPartnerInTolerance) {
  const std::vector<TumRow> depth{{100, "", 1}, {200, "", 2}, {300, "", 3}, {400, "", 4}};
  const std::vector<TumRow> rgb{{90, "", 1}, {215, "", 2}, {290, "", 3}, {600, "", 4}};
  const std::vector<int> partner = associate_nearest(depth, rgb, 15);
  EXPECT_EQ(partner, (std::vector<int>{0, 1, 2, -1}));
}

// A TUM RGB-D sequence written by the test: n frames at 30 Hz, 64x48.
class TumRgbdSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("stepguard-tum-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "depth");
    fs::create_directories(dir_ / "rgb");
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string stamp(int i) { return "1305031102." + std::to_string(100000 + 33333 * i); }

  void write(int frames, bool rgb = true) {
    std::ofstream depth_txt(dir_ / "depth.txt");
    std::ofstream rgb_txt(dir_ / "rgb.txt");
    depth_txt << "# depth maps\n# file: 'test'\n# timestamp filename\n";
    rgb_txt << "# color images\n# timestamp filename\n";
    for (int i = 0; i < frames; ++i) {
      depth_txt << stamp(i) << " depth/" << stamp(i) << ".png\n";
      cv::imwrite((dir_ / "depth" / (stamp(i) + ".png")).string(),
                  cv::Mat(48, 64, CV_16UC1, cv::Scalar(5000 + 100 * i)));
      if (rgb) {
        // Colour a few milliseconds off, as a Kinect's two streams are.
        const std::string t = "1305031102." + std::to_string(100000 + 33333 * i + 4000);
        rgb_txt << t << " rgb/" << t << ".png\n";
        cv::imwrite((dir_ / "rgb" / (t + ".png")).string(),
                    cv::Mat(48, 64, CV_8UC3, cv::Scalar(10 * i, 10 * i, 10 * i)));
      }
    }
    if (!rgb) {
      rgb_txt.close();
      fs::remove(dir_ / "rgb.txt");
    }
  }

  TumRgbdSource open(BadFramePolicy policy = BadFramePolicy::kFail,
                     std::vector<std::string>* warnings = nullptr) {
    RecordingParams params;
    params.on_bad_frame = policy;
    return TumRgbdSource(dir_.string(), DepthParams{}, params, ReplayOptions{false, false, 0},
                         [warnings](std::string_view m) {
                           if (warnings) {
                             warnings->emplace_back(m);
                           }
                         });
  }

  // The message of the error the second read raises (the first frame is sound).
  std::string second_frame_error() {
    TumRgbdSource source = open();
    StereoFrame frame;
    EXPECT_TRUE(source.read(frame));
    try {
      source.read(frame);
    } catch (const RecordingError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no error";
    return {};
  }

  fs::path dir_;
};

TEST_F(TumRgbdSourceTest, DeliversDepthWithItsGreyViewAndExactTimestamps) {
  write(4);
  TumRgbdSource source = open();
  EXPECT_EQ(source.frame_size(), cv::Size(64, 48));
  StereoFrame frame;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(source.read(frame)) << i;
    EXPECT_EQ(frame.index, static_cast<std::uint64_t>(i));
    EXPECT_EQ(frame.t_ns, 1'305'031'102'100'000'000LL + 33'333'000LL * i);
    ASSERT_EQ(frame.depth.type(), CV_16UC1);
    EXPECT_EQ(frame.depth.at<std::uint16_t>(5, 5), 5000 + 100 * i);
    EXPECT_EQ(frame.depth_units_per_m, 5000.0);
    ASSERT_EQ(frame.left.type(), CV_8UC1);
    EXPECT_EQ(frame.left.at<std::uint8_t>(5, 5), 10 * i);
    EXPECT_TRUE(frame.right.empty());
  }
  EXPECT_FALSE(source.read(frame));
  EXPECT_EQ(source.stats().delivered, 4U);
  EXPECT_EQ(source.stats().unpaired_left, 0U);
}

TEST_F(TumRgbdSourceTest, DepthAloneHasNoGreyView) {
  write(2, false);
  TumRgbdSource source = open();
  StereoFrame frame;
  ASSERT_TRUE(source.read(frame));
  EXPECT_TRUE(frame.left.empty());
  EXPECT_EQ(frame.depth.at<std::uint16_t>(0, 0), 5000);
}

TEST_F(TumRgbdSourceTest, ABrokenDepthMapNamesFileLineAndFrame) {
  write(3);
  std::ofstream(dir_ / "depth" / (stamp(1) + ".png")) << "not a png";
  const std::string message = second_frame_error();
  EXPECT_NE(message.find(stamp(1) + ".png"), std::string::npos) << message;
  EXPECT_NE(message.find("depth.txt line 5, frame 1"), std::string::npos) << message;
  // Skipped and counted when asked.
  std::vector<std::string> warnings;
  TumRgbdSource skipping = open(BadFramePolicy::kSkip, &warnings);
  StereoFrame frame;
  int delivered = 0;
  while (skipping.read(frame)) {
    ++delivered;
  }
  EXPECT_EQ(delivered, 2);
  EXPECT_EQ(skipping.stats().skipped_frames, 1U);
  ASSERT_EQ(warnings.size(), 1U);
  EXPECT_NE(warnings[0].find("frame skipped"), std::string::npos);
}

TEST_F(TumRgbdSourceTest, AnEightBitDepthMapIsRefused) {
  write(2);
  cv::imwrite((dir_ / "depth" / (stamp(1) + ".png")).string(),
              cv::Mat(48, 64, CV_8UC1, cv::Scalar(9)));
  const std::string message = second_frame_error();
  EXPECT_NE(message.find("16-bit"), std::string::npos) << message;
}

TEST_F(TumRgbdSourceTest, AMalformedIndexNamesItsLine) {
  write(2);
  std::ofstream(dir_ / "depth.txt", std::ios::app) << "1305031103.x depth/a.png\n";
  try {
    open();
    FAIL() << "no error";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("depth.txt:6: timestamp '1305031103.x'"),
              std::string::npos)
        << e.what();
  }
  fs::remove(dir_ / "depth.txt");
  EXPECT_THROW(open(), RecordingError);
}

// A rendered depth camera (the scene generator's Kinect model) over the seed's floor and a
// curb: the ground fit, tracking and classification downstream of the conversion find the
// rig's mount and the drop as they do from stereo.
TEST(DepthCameraStages, ARenderedDepthFrameGivesTheMountAndTheDrop) {
  scenegen::Scene scene = scenegen::preset("curb-12cm");
  scenegen::set_resolution(scene, 640, 480);
  const scenegen::Renderer renderer(scene);
  Config config;
  config.source.type = SourceType::kTumRgbd;
  config.depth.focal_px = scene.rig.focal_px;
  config.depth.cx_px = scene.rig.cx();
  config.depth.cy_px = scene.rig.cy();
  config.rectifier = {160, 120};
  const PipelineParams p = pipeline_params(config, configured_calibration(config));
  StereoStages stages(p);

  StereoFrame frame;
  DisparityFrame disparity;
  HazardReport report;
  auto look = [&](double edge_ahead_m, std::uint64_t index) {
    // Stand edge_ahead_m before the curb's edge.
    const double edge_z = scene.edges.front().z_m;
    const scenegen::StereoPair pair =
        renderer.render(renderer.pose_at(0.0, edge_z - edge_ahead_m), index);
    frame.left = pair.left;
    frame.depth =
        scenegen::tum_depth_image(pair.disparity, scene.rig.focal_px, scene.rig.baseline_m, index);
    frame.depth_units_per_m = 5000.0;
    frame.index = index;
    frame.t_ns = static_cast<std::int64_t>(index) * 50'000'000;
    stages.match(frame, disparity);
    stages.perceive(disparity, report);
  };
  look(3.0, 0);  // the edge beyond the floor the camera sees
  EXPECT_EQ(disparity.valid_roi, cv::Rect(0, 0, 160, 120));
  EXPECT_TRUE(report.ground.fit_found);
  EXPECT_NEAR(report.ground.mount.camera_height_m, scene.rig.camera_height_m, 0.02);
  EXPECT_NEAR(report.ground.mount.tilt_deg, scene.rig.tilt_deg, 1.0);
  EXPECT_EQ(report.dropoff.state, DropOffState::kSafe);
  EXPECT_GT(report.valid_depth_share, 0.95);
  look(0.8, 1);  // the drop inside the danger band
  EXPECT_EQ(report.dropoff.state, DropOffState::kDanger);
}

}  // namespace
}  // namespace stepguard::depth_camera_test
