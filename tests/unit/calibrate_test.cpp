// `stepguard calibrate`: the stereo rig from OpenCV's real chessboard pairs
// (../shared/data/calib/opencv-chessboard, see its SOURCES.txt), and the mount from a
// rendered flat floor seen standing still.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "config/config_loader.h"
#include "daemon/tools/calibrate.h"
#include "drivers/calibration_io.h"
#include "drivers/image_files.h"
#include "drivers/jpeg_file.h"
#include "drivers/replay_source.h"
#include "pipeline/calibration/stereo_calibrator.h"
#include "support/test_paths.h"
#include "tools/scenegen/presets.h"
#include "tools/scenegen/sequence.h"

namespace stepguard::calibrate_test {
namespace {

namespace fs = std::filesystem;

const std::string kData = STEPGUARD_SHARED_DATA_DIR "/calib/opencv-chessboard";
const std::string kTeddy = STEPGUARD_SHARED_DATA_DIR "/middlebury/teddy/im2.png";

// A fresh directory, removed at the end of the test.
struct TempDir {
  std::string pattern = "/tmp/calibrate_test_XXXXXX";
  fs::path path = mkdtemp(pattern.data());
  ~TempDir() { fs::remove_all(path, ec); }
  std::error_code ec;
};

void write_file(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

// The sample's board: 9x6 inner corners. The square's true size is not in the data set;
// 25 mm is the CLI's example and only scales T.
StereoCalibrateRequest sample_request(const std::string& input) {
  StereoCalibrateRequest request;
  request.input = input;
  request.board = {9, 6};
  request.square_mm = 25.0;
  return request;
}

// |T| of the previous user's result (OpenCV's stereo_calib sample, extrinsics.yml). That
// sample's squareSize defaults to 1, so its T is in squares.
double reference_baseline_squares() {
  cv::FileStorage extrinsics(kData + "/extrinsics.yml", cv::FileStorage::READ);
  cv::Mat T;
  extrinsics["T"] >> T;
  return cv::norm(T);
}

// One calibration of the 13 sample pairs shared by the tests that read it (~1 s).
const StereoCalibrationRun& sample_run() {
  static const StereoCalibrationRun run =
      calibrate_stereo_input(Config{}, sample_request(kData), stdout);
  return run;
}

TEST(JpegFile, DecodesTheSampleViewsToGrey) {
  std::string error;
  const cv::Mat left = read_grey_picture(kData + "/left01.jpg", error);
  ASSERT_FALSE(left.empty()) << error;
  EXPECT_EQ(left.size(), cv::Size(640, 480));
  EXPECT_EQ(left.type(), CV_8UC1);
  // Mid-grey on average, with the board's black and white squares.
  double low = 0.0, high = 0.0;
  cv::minMaxLoc(left, &low, &high);
  EXPECT_LT(low, 40.0);
  EXPECT_GT(high, 200.0);
  // Bit for bit what cv::imread gives (the test binary links imgcodecs; the service not).
  const cv::Mat reference = cv::imread(kData + "/right07.jpg", cv::IMREAD_GRAYSCALE);
  const cv::Mat ours = read_grey_picture(kData + "/right07.jpg", error);
  ASSERT_EQ(ours.size(), reference.size());
  EXPECT_EQ(cv::norm(ours, reference, cv::NORM_INF), 0.0);
  EXPECT_TRUE(read_grey_picture(kData + "/SOURCES.txt", error).empty());
  EXPECT_FALSE(error.empty());
  EXPECT_TRUE(read_grey_picture(kData + "/missing.jpg", error).empty());
  EXPECT_EQ(error, "No such file or directory");
}

TEST(CalibrateStereo, FolderPairsAreMatchedByTheirNames) {
  std::vector<RejectedView> unmatched;
  const std::vector<ImageFilePair> pairs = find_image_pairs(kData, unmatched);
  ASSERT_EQ(pairs.size(), 13U);  // 01..09, 11..14: the set has no pair 10
  EXPECT_TRUE(unmatched.empty());
  EXPECT_EQ(pairs.front().name, "01");
  EXPECT_EQ(fs::path(pairs.front().left).filename(), "left01.jpg");
  EXPECT_EQ(fs::path(pairs.front().right).filename(), "right01.jpg");
  EXPECT_EQ(pairs.back().name, "14");
}

TEST(CalibrateStereo, OpenCvSamplePairsGiveTheRigBack) {
  const StereoCalibrationRun& run = sample_run();
  const StereoCalibratorResult& r = run.result;
  for (const RejectedView& v : run.collected.rejected) {
    ADD_FAILURE() << "rejected " << v.name << ": " << v.reason;
  }
  EXPECT_EQ(r.used_views, 13);
  EXPECT_EQ(run.collected.image_size, cv::Size(640, 480));

  const double reference = reference_baseline_squares();
  const double ours = r.baseline_m / 0.025;  // metres over the square's 25 mm: squares
  std::printf(
      "stereo RMS %.3f px (left alone %.3f, right alone %.3f); rectified rows mean "
      "%.3f px, max %.3f px; baseline %.2f mm = %.4f squares, reference %.4f squares "
      "(%+.2f %%)\n",
      r.stereo_rms_px, r.left_rms_px, r.right_rms_px, r.row_mean_px, r.row_max_px,
      r.baseline_m * 1000.0, ours, reference, 100.0 * (ours / reference - 1.0));
  // Bounds from what this set gives (printed above: stereo 0.197 px, each camera alone
  // 0.18 px, rows 0.106 px mean and 0.61 px at worst, the worst view 0.30 px), with about
  // 50 % of margin. OpenCV's stereo_calib sample reports 0.4-0.5 px on the same images:
  // its 11x11 cornerSubPix window pulls the rim corners of the tilted views
  // (pipeline/calibration/chessboard_corners.h); with it this code measured 0.447 px and rows up to
  // 3.6 px off, so these bounds would catch that regression.
  EXPECT_LT(r.stereo_rms_px, 0.3);
  EXPECT_LT(r.left_rms_px, 0.3);
  EXPECT_LT(r.right_rms_px, 0.3);
  EXPECT_LT(r.row_mean_px, 0.2);
  EXPECT_LT(r.row_max_px, 1.0);
  // The previous user's calibration of the same images (rational model, intrinsics
  // refined jointly, the 11x11 window) gives the same baseline within 1 % (-0.47 %
  // measured): T there is in squares, ours in metres over 25 mm squares.
  EXPECT_NEAR(ours, reference, 0.01 * reference);
  // A horizontal rig: the right camera sits along the left's -x (OpenCV: X1 = R X0 + T).
  EXPECT_LT(r.calibration.T[0], 0.0);
  EXPECT_LT(std::abs(r.calibration.T[1]), 0.05 * r.baseline_m);
  EXPECT_NEAR(r.calibration.left.K(0, 0), 534.0, 15.0);  // the reference's 534 px
  EXPECT_NEAR(r.calibration.right.K(0, 0), 534.0, 15.0);
  for (const ViewCalibrationError& v : r.views) {
    EXPECT_FALSE(v.rejected) << v.name;
    EXPECT_LT(v.left_rms_px, 0.5) << v.name;
    EXPECT_LT(v.right_rms_px, 0.5) << v.name;
  }
}

TEST(CalibrateStereo, ViewsWithoutTheBoardAreRejectedAndNamed) {
  TempDir dir;
  for (const fs::directory_entry& entry : fs::directory_iterator(kData)) {
    if (entry.path().extension() == ".jpg") {
      fs::copy_file(entry.path(), dir.path / entry.path().filename());
    }
  }
  // A Middlebury view (no chessboard) at the rig's size, as the right image of pair 20.
  std::string error;
  const cv::Mat teddy = read_grey_image(kTeddy, GreyDepth::k8Bit, error);
  ASSERT_FALSE(teddy.empty()) << error;
  cv::Mat teddy_640;
  cv::resize(teddy, teddy_640, cv::Size(640, 480), 0.0, 0.0, cv::INTER_AREA);
  fs::copy_file(dir.path / "left01.jpg", dir.path / "left20.jpg");
  write_file(dir.path / "right20.png", encode_png(teddy_640));
  // A blank pair, the board in neither image.
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  write_file(dir.path / "left21.png", encode_png(blank));
  write_file(dir.path / "right21.png", encode_png(blank));
  // A view of another size, and a left image without its right one.
  write_file(dir.path / "left22.png", encode_png(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0))));
  fs::copy_file(dir.path / "right01.jpg", dir.path / "right22.jpg");
  fs::copy_file(dir.path / "left01.jpg", dir.path / "left23.jpg");

  const StereoCalibrationRun run =
      calibrate_stereo_input(Config{}, sample_request(dir.path.string()), stdout);
  std::map<std::string, std::string> rejected;
  for (const RejectedView& v : run.collected.rejected) {
    rejected[v.name] = v.reason;
  }
  ASSERT_EQ(rejected.size(), 4U);
  EXPECT_EQ(rejected.at("left20.jpg + right20.png"),
            "chessboard (9x6 inner corners) not found in right20.png");
  EXPECT_EQ(rejected.at("left21.png + right21.png"),
            "chessboard (9x6 inner corners) not found in left21.png nor right21.png");
  EXPECT_EQ(rejected.at("left22.png + right22.jpg"),
            "left22.png is 320x240, the views are 640x480");
  EXPECT_EQ(rejected.at("left23.jpg"), "no right23.* beside it");
  // The good views still make the same calibration.
  EXPECT_EQ(run.result.used_views, 13);
  EXPECT_NEAR(run.result.baseline_m, sample_run().result.baseline_m, 1e-9);
}

TEST(CalibrateStereo, TooFewViewsIsAnErrorSayingSo) {
  std::vector<StereoViewCorners> views(2);
  const StereoCalibratorParams params;
  views[0] = {"a", std::vector<cv::Point2f>(54), std::vector<cv::Point2f>(54)};
  views[1] = {"b", std::vector<cv::Point2f>(54), std::vector<cv::Point2f>(40)};
  try {
    calibrate_stereo(views, cv::Size(640, 480), params);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "b: 54 left and 40 right corners, the board has 54");
  }
  views.pop_back();
  EXPECT_THROW(calibrate_stereo(views, cv::Size(640, 480), params), std::invalid_argument);
}

TEST(CalibrateStereo, OutlierRejectionNamesTheViewItDrops) {
  // The sample's views with one corrupted: its right corners shifted 3 px down, as a
  // board found one row off would not be, but a rolling-shutter smear could be.
  std::vector<StereoViewCorners> views = sample_run().collected.views;
  for (cv::Point2f& p : views[4].right) {
    p.y += 3.0F;
  }
  StereoCalibratorParams params;
  params.board.square_m = 0.025;
  params.outlier_factor = 3.0;
  const StereoCalibratorResult r = calibrate_stereo(views, cv::Size(640, 480), params);
  EXPECT_EQ(r.used_views, 12);
  ASSERT_TRUE(r.views[4].rejected);
  EXPECT_NE(r.views[4].reason.find("outlier: stereo RMS"), std::string::npos) << r.views[4].reason;
  std::printf("%s: %s\n", r.views[4].name.c_str(), r.views[4].reason.c_str());
  EXPECT_LT(r.stereo_rms_px, 0.5);
  EXPECT_NEAR(r.baseline_m, sample_run().result.baseline_m, 0.01 * sample_run().result.baseline_m);
}

TEST(CalibrateStereo, WrittenFileRoundTrips) {
  TempDir dir;
  const std::string path = (dir.path / "stereo.yaml").string();
  StereoCalibrateRequest request = sample_request(kData);
  request.write_path = path;
  ASSERT_EQ(run_calibrate_stereo(Config{}, request), 0);
  const StereoCalibration read = read_calibration_file(path);
  const StereoCalibration& wrote = sample_run().result.calibration;
  EXPECT_EQ(read.image_size, cv::Size(640, 480));
  EXPECT_LT(cv::norm(read.left.K, wrote.left.K, cv::NORM_INF), 1e-9);
  EXPECT_LT(cv::norm(read.right.K, wrote.right.K, cv::NORM_INF), 1e-9);
  EXPECT_EQ(read.left.D, wrote.left.D);
  EXPECT_EQ(read.right.D, wrote.right.D);
  EXPECT_LT(cv::norm(read.R, wrote.R, cv::NORM_INF), 1e-12);
  EXPECT_LT(cv::norm(read.T, wrote.T, cv::NORM_INF), 1e-12);
  EXPECT_NEAR(cv::norm(read.T), sample_run().result.baseline_m, 1e-12);  // metres
}

TEST(CalibrateStereo, RecordingFramesAreTakenAsTheyComeEverySoOften) {
  // The 13 sample pairs as an EuRoC recording, one pair a second, each shown twice (a
  // rig held still): --every 1.5 s takes each pair once, the second showing skipped.
  TempDir dir;
  std::vector<RejectedView> unmatched;
  const std::vector<ImageFilePair> pairs = find_image_pairs(kData, unmatched);
  for (const char* cam : {"cam0", "cam1"}) {
    fs::create_directories(dir.path / "mav0" / cam / "data");
    std::ofstream csv(dir.path / "mav0" / cam / "data.csv");
    csv << "#timestamp [ns],filename\n";
    std::int64_t t = 1'000'000'000;
    for (const ImageFilePair& pair : pairs) {
      std::string error;
      const cv::Mat image = read_grey_picture(cam[3] == '0' ? pair.left : pair.right, error);
      for (int repeat = 0; repeat < 2; ++repeat, t += 1'000'000'000) {
        const std::string name = std::to_string(t) + ".png";
        write_file(dir.path / "mav0" / cam / "data" / name, encode_png(image));
        csv << t << "," << name << "\n";
      }
    }
  }
  StereoCalibrateRequest request = sample_request(dir.path.string());
  request.every_s = 1.5;
  request.views = 0;
  const StereoCalibrationRun run = calibrate_stereo_input(Config{}, request, stdout);
  ASSERT_EQ(run.collected.views.size(), 13U);
  EXPECT_EQ(run.collected.views[1].name, "frame 2 (t 3000000000 ns)");
  // PNG keeps the JPEG's decoded pixels: the same corners, the same rig.
  EXPECT_NEAR(run.result.baseline_m, sample_run().result.baseline_m, 1e-9);
  EXPECT_NEAR(run.result.stereo_rms_px, sample_run().result.stereo_rms_px, 1e-9);
}

TEST(CalibrateMount, StandingStillOverAFlatFloorGivesTheMount) {
  // A rig held still (no walking motion) at a mount the config does not know.
  scenegen::Scene scene = scenegen::preset("flat-floor");
  scenegen::set_resolution(scene, 320, 240);
  scene.rig.camera_height_m = 0.70;
  scene.rig.tilt_deg = 33.0;
  scene.walk.speed_mps = 0.0;
  scene.walk.duration_s = 1.0;
  scene.render.noise_sigma = 2.0;
  TempDir dir;
  const std::string recording = (dir.path / "still").string();
  scenegen::write_sequence(scene, recording);

  const Config config;  // the seed's mount, 0.78 m at 38 degrees: 8 cm and 5 degrees off
  MountCalibrateRequest request;
  request.recording = recording;
  const MountCalibration m = measure_mount(config, request, stdout);
  std::printf(
      "height %.4f m (truth 0.70, %+.1f mm), tilt %.3f deg (truth 33, %+.3f), roll "
      "%.3f deg (truth 0)\n",
      m.mean.camera_height_m, 1000.0 * (m.mean.camera_height_m - 0.70), m.mean.tilt_deg,
      m.mean.tilt_deg - 33.0, m.mean.roll_deg);
  EXPECT_EQ(m.frames, 20);
  EXPECT_EQ(m.fits, 20);
  EXPECT_NEAR(m.mean.camera_height_m, 0.70, 0.02);
  EXPECT_NEAR(m.mean.tilt_deg, 33.0, 1.0);
  EXPECT_NEAR(m.mean.roll_deg, 0.0, 1.0);
  EXPECT_LT(m.stddev.camera_height_m, 0.01);
  EXPECT_TRUE(m.steady(MountCalibrationParams{}));

  // The overlay layers over the config it was measured with.
  const std::string overlay = (dir.path / "mount.yaml").string();
  request.write_path = overlay;
  ASSERT_EQ(run_calibrate_mount(config, request), 0);
  const Config layered = load_config_file(overlay, config);
  EXPECT_NEAR(layered.mount.camera_height_m, m.mean.camera_height_m, 1e-4);
  EXPECT_NEAR(layered.mount.tilt_deg, m.mean.tilt_deg, 1e-3);
  EXPECT_NEAR(layered.mount.roll_deg, m.mean.roll_deg, 1e-3);
  EXPECT_EQ(layered.matcher.engine, config.matcher.engine);  // the rest stays the site's
}

TEST(CalibrateMount, FitsAreAveragedWithoutTheRefusedAndTheOutliers) {
  std::vector<GroundFit> fits(12);
  for (std::size_t i = 0; i < fits.size(); ++i) {
    fits[i].found = true;
    fits[i].refusal = GroundFitRefusal::kNone;
    const double spread = static_cast<double>(i % 4) - 1.5;  // -1.5 .. 1.5
    fits[i].mount = {0.80 + 0.001 * spread, 35.0 + 0.1 * spread, 1.0};
  }
  fits[3].mount.camera_height_m = 0.95;  // someone walked through the view
  fits[7].found = false;
  fits[7].refusal = GroundFitRefusal::kThinSupport;
  const MountCalibration m = average_mount_fits(fits, MountCalibrationParams{});
  EXPECT_EQ(m.frames, 12);
  EXPECT_EQ(m.fits, 11);
  EXPECT_EQ(m.outliers, 1);
  EXPECT_EQ(m.kept, 10);
  EXPECT_EQ(m.refusals.at(static_cast<std::size_t>(GroundFitRefusal::kThinSupport)), 1);
  EXPECT_NEAR(m.mean.camera_height_m, 0.80, 1e-3);
  EXPECT_NEAR(m.mean.tilt_deg, 35.0, 0.1);
  EXPECT_NEAR(m.stddev.camera_height_m, 0.0012, 3e-4);
  EXPECT_NEAR(m.mean.roll_deg, 1.0, 1e-9);
  EXPECT_NEAR(m.stddev.roll_deg, 0.0, 1e-9);
  EXPECT_GT(m.stddev.tilt_deg, 0.09);
}

}  // namespace
}  // namespace stepguard::calibrate_test
