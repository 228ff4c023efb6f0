// The scene generator's impaired rigs (issue 23): each impairment does to the images what
// a real rig's does, measured on the rendered pixels and rays, and the matrix's axes
// render at every level.

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "support/test_paths.h"
#include "tools/scenegen/impairment_matrix.h"
#include "tools/scenegen/photo_texture.h"
#include "tools/scenegen/presets.h"
#include "tools/scenegen/render.h"
#include "tools/scenegen/scene_yaml.h"

namespace stepguard::scenegen {
namespace {

// A flat floor seen by a 320x240 rig, no noise: every difference is the impairment's.
Scene floor_scene() {
  Scene scene = preset("flat-floor");
  set_resolution(scene, 320, 240);
  return scene;
}

StereoPair render_at(const Scene& scene, std::uint64_t frame = 0) {
  const Renderer renderer(scene);
  return renderer.render(renderer.pose_at(0.0, 0.0), frame);
}

// The shift that moves b onto a (phase correlation, sub-pixel), on a region of both.
cv::Point2d shift(const cv::Mat& a, const cv::Mat& b, const cv::Rect& roi) {
  cv::Mat fa, fb;
  a(roi).convertTo(fa, CV_64F);
  b(roi).convertTo(fb, CV_64F);
  return cv::phaseCorrelate(fa, fb);
}

double mean_of(const cv::Mat& image, const cv::Rect& roi) {
  return cv::mean(image(roi))[0];
}

TEST(Impairments, RowOffsetMovesTheRightViewDownAndLeavesTheLeft) {
  Scene scene = floor_scene();
  const StereoPair ideal = render_at(scene);
  scene.impairments.right.cy_px = 1.0;
  const StereoPair impaired = render_at(scene);
  EXPECT_EQ(cv::norm(ideal.left, impaired.left, cv::NORM_L1), 0.0);
  // The floor's rows far from the image's ends, where perspective changes least per row.
  const cv::Point2d moved = shift(ideal.right, impaired.right, cv::Rect(40, 60, 240, 120));
  EXPECT_NEAR(std::abs(moved.y), 1.0, 0.15);
  EXPECT_NEAR(moved.x, 0.0, 0.15);
}

TEST(Impairments, RowSkewMovesTheRowsOppositeWaysAtTheTwoEnds) {
  Scene scene = floor_scene();
  const StereoPair ideal = render_at(scene);
  apply_impairment(scene, "row-skew=severe");  // 2 px at the image's ends
  const StereoPair impaired = render_at(scene);
  const cv::Point2d left_end = shift(ideal.right, impaired.right, cv::Rect(0, 60, 64, 120));
  const cv::Point2d right_end = shift(ideal.right, impaired.right, cv::Rect(256, 60, 64, 120));
  // The strips' centres are 128 px from the image centre of 160: 2 px x 128 / 160.
  EXPECT_NEAR(left_end.y, -right_end.y, 0.3);
  EXPECT_NEAR(std::abs(left_end.y), 1.6, 0.4);
}

TEST(Impairments, DistortionShiftsTheRightRaysByTheBendAtTheImageEnds) {
  Scene scene = floor_scene();
  const Renderer ideal(scene);
  apply_impairment(scene, "distortion=target");  // 0.5 px at the ends of the middle row
  const Renderer impaired(scene);
  const CameraPose pose = ideal.pose_at(0.0, 0.0);
  const double cx = scene.rig.cx(), cy = scene.rig.cy(), half = 0.5 * scene.rig.width;
  // At the centre nothing moves; at the end the impaired ray is the ideal one half a pixel
  // further out, so the floor's disparity there is half a pixel off.
  const Hit centre = impaired.cast_pixel(pose, cx, cy, true);
  const Hit centre_ideal = ideal.cast_pixel(pose, cx, cy, true);
  EXPECT_NEAR(centre.point.x, centre_ideal.point.x, 1e-9);
  for (const double side : {-1.0, 1.0}) {
    const Hit end = impaired.cast_pixel(pose, cx + side * half, cy, true);
    const Hit bent = ideal.cast_pixel(pose, cx + side * (half + 0.5), cy, true);
    const Hit straight = ideal.cast_pixel(pose, cx + side * half, cy, true);
    EXPECT_NEAR(end.point.x, bent.point.x, 1e-4);
    EXPECT_GT(std::abs(end.point.x - straight.point.x), 1e-3);
  }
}

TEST(Impairments, GainAndGammaChangeTheRightViewsBrightnessAsTheSensorWould) {
  Scene scene = floor_scene();
  const StereoPair ideal = render_at(scene);
  Scene darker = scene;
  darker.impairments.right.gain = 0.75;
  const StereoPair dark = render_at(darker);
  const cv::Rect all(0, 0, 320, 240);
  EXPECT_NEAR(mean_of(dark.right, all) / mean_of(ideal.right, all), 0.75, 0.01);
  EXPECT_EQ(cv::norm(ideal.left, dark.left, cv::NORM_L1), 0.0);

  Scene curved = scene;
  curved.impairments.right.gamma = 1.25;
  const StereoPair gamma = render_at(curved);
  int checked = 0;
  for (int y = 0; y < 240; y += 3) {
    for (int x = 0; x < 320; x += 3) {
      const double in = ideal.right.at<std::uint8_t>(y, x);
      if (in < 50.0) {
        continue;  // the curve is steep in the dark: the 8-bit rounding of its input shows
      }
      EXPECT_NEAR(gamma.right.at<std::uint8_t>(y, x), 255.0 * std::pow(in / 255.0, 0.8), 2.0);
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(Impairments, VignettingDarkensTheCornersAndNotTheCentre) {
  Scene scene = floor_scene();
  const StereoPair ideal = render_at(scene);
  scene.impairments.left.vignetting = 0.3;
  const StereoPair impaired = render_at(scene);
  const cv::Rect centre(150, 110, 20, 20), corner(300, 220, 20, 20);
  EXPECT_NEAR(mean_of(impaired.left, centre) / mean_of(ideal.left, centre), 1.0, 0.01);
  // The block's centre is at 0.88 of the corner's squared radius: 1 - 0.3 x 0.88.
  EXPECT_NEAR(mean_of(impaired.left, corner) / mean_of(ideal.left, corner), 0.74, 0.02);
}

TEST(Impairments, ShotNoiseGrowsWithTheBrightnessAndTheFixedPatternStays) {
  Scene scene = floor_scene();
  scene.impairments.noise = {2000.0, 0.0};
  const Renderer renderer(scene);
  const CameraPose pose = renderer.pose_at(0.0, 0.0);
  const StereoPair a = renderer.render(pose, 1), b = renderer.render(pose, 2);
  // Two frames of the same view differ by the noise alone: its variance, twice a frame's,
  // is 2 x grey x 255 / full well for shot noise.
  double sum[2] = {0.0, 0.0}, expected[2] = {0.0, 0.0};
  int n[2] = {0, 0};
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      const double ga = a.left.at<std::uint8_t>(y, x), gb = b.left.at<std::uint8_t>(y, x);
      const double mean = 0.5 * (ga + gb);
      const int bin = mean < 110.0 ? 0 : mean > 150.0 ? 1 : -1;
      if (bin < 0) {
        continue;
      }
      sum[bin] += (ga - gb) * (ga - gb);
      expected[bin] += 2.0 * mean * 255.0 / 2000.0 + 2.0 / 12.0;  // and the 8-bit rounding
      ++n[bin];
    }
  }
  ASSERT_GT(n[0], 1000);
  ASSERT_GT(n[1], 1000);
  EXPECT_NEAR(sum[0] / expected[0], 1.0, 0.15);
  EXPECT_NEAR(sum[1] / expected[1], 1.0, 0.15);
  EXPECT_GT(sum[1] / n[1], 1.2 * sum[0] / n[0]);

  Scene patterned = floor_scene();
  patterned.impairments.right.prnu = 0.02;
  patterned.impairments.right.dsnu_grey = 2.0;
  const Renderer fixed(patterned);
  const StereoPair f1 = fixed.render(pose, 1), f2 = fixed.render(pose, 2);
  EXPECT_EQ(cv::norm(f1.right, f2.right, cv::NORM_L1), 0.0);  // the same in every frame
  const StereoPair plain = render_at(floor_scene(), 1);
  EXPECT_GT(cv::norm(f1.right, plain.right, cv::NORM_L1) / (320.0 * 240.0), 1.0);
}

TEST(Impairments, ExposureStepsComeEverySoOftenTheRightViewAFrameLate) {
  Scene scene = floor_scene();
  scene.impairments.exposure_steps = {1.0, 0.2, 1};  // 20 frames at 20 Hz
  const Renderer renderer(scene);
  const CameraPose pose = renderer.pose_at(0.0, 0.0);
  const cv::Rect all(0, 0, 320, 240);
  const StereoPair before = renderer.render(pose, 19), step = renderer.render(pose, 20),
                   after = renderer.render(pose, 21), back = renderer.render(pose, 40);
  EXPECT_NEAR(mean_of(step.left, all) / mean_of(before.left, all), 1.2, 0.01);
  EXPECT_NEAR(mean_of(step.right, all) / mean_of(before.right, all), 1.0, 0.01);
  EXPECT_NEAR(mean_of(after.right, all) / mean_of(before.right, all), 1.2, 0.01);
  EXPECT_NEAR(mean_of(back.left, all) / mean_of(before.left, all), 1.0, 0.01);
}

TEST(Impairments, RollingShutterRendersEachRowWhereTheRigIsThen) {
  Scene scene = floor_scene();
  scene.impairments.readout_s = 0.02;
  const Renderer renderer(scene);
  const Renderer still(floor_scene());
  // Walking forward at 1 m/s while the rig pitches at 50 degrees a second.
  const auto moving = [&](double dt_s) {
    CameraPose pose = still.pose_at(0.0, dt_s);
    pose.tilt_deg += 50.0 * dt_s;
    return pose;
  };
  const StereoPair skewed = renderer.render(moving, 0);
  const StereoPair first = still.render(moving(0.0), 0);
  const StereoPair last = still.render(moving(0.02), 0);
  EXPECT_EQ(cv::norm(skewed.left.row(0), first.left.row(0), cv::NORM_L1), 0.0);
  EXPECT_EQ(cv::norm(skewed.left.row(239), last.left.row(239), cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(skewed.left.row(239), first.left.row(239), cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(skewed.disparity.row(239), first.disparity.row(239), cv::NORM_L1), 0.0);
}

// The image's fine detail: the variance of its Laplacian.
double sharpness(const cv::Mat& image) {
  cv::Mat laplacian;
  cv::Laplacian(image, laplacian, CV_64F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(laplacian, mean, stddev);
  return stddev[0] * stddev[0];
}

TEST(Impairments, MotionBlurSmearsAMovingRigAndLeavesAStillOne) {
  Scene scene = floor_scene();
  scene.impairments.exposure_s = 1.0 / 30.0;
  const Renderer blurred(scene);
  const Renderer sharp(floor_scene());
  const auto swaying = [&](double dt_s) {
    CameraPose pose = sharp.pose_at(0.0, dt_s);
    pose.roll_deg += 60.0 * dt_s;  // a sway of 60 degrees a second: 2 degrees a frame
    return pose;
  };
  const StereoPair smeared = blurred.render(swaying, 0);
  const StereoPair crisp = sharp.render(swaying(1.0 / 60.0), 0);
  EXPECT_LT(sharpness(smeared.left), 0.7 * sharpness(crisp.left));
  // Still: the exposure's samples all see the same image.
  const CameraPose pose = sharp.pose_at(0.0, 0.0);
  EXPECT_LE(cv::norm(blurred.render(pose, 0).left, sharp.render(pose, 0).left, cv::NORM_INF), 1.0);
}

TEST(Impairments, ThePhotographTilesTheFloorWithItsOwnContrast) {
  const std::string photo = STEPGUARD_SHARED_DATA_DIR "/real/kinect2-stairs/0000_color.png";
  const PhotoTexture carpet(photo, {400, 110, 800, 230}, 0.001);
  EXPECT_EQ(carpet.width(), 800);
  EXPECT_EQ(carpet.height(), 230);
  // Zero mean, and the photographs' own relative contrast: a few per cent, far fainter
  // than the procedural texture's 25 % (render.h, kTextureGain).
  const PhotoTexture terrazzo(photo, {1520, 30, 390, 300}, 0.001);
  double sum = 0.0, carpet2 = 0.0, terrazzo2 = 0.0;
  int n = 0;
  for (double v = 0.0; v < 0.2; v += 0.0013) {
    for (double u = 0.0; u < 0.3; u += 0.0017) {
      sum += carpet.at(u, v);
      carpet2 += carpet.at(u, v) * carpet.at(u, v);
      terrazzo2 += terrazzo.at(u, v) * terrazzo.at(u, v);
      ++n;
    }
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  for (const double contrast : {std::sqrt(carpet2 / n), std::sqrt(terrazzo2 / n)}) {
    EXPECT_GT(contrast, 0.02);
    EXPECT_LT(contrast, 0.15);
  }
  // Mirrored: no seam where one copy meets the next (0.8 m: the carpet crop's width).
  EXPECT_NEAR(carpet.at(0.7999, 0.1), carpet.at(0.8001, 0.1), 0.05);

  EXPECT_THROW(PhotoTexture(STEPGUARD_SHARED_DATA_DIR "/no-such-image.png", {}, 0.001), SceneError);
  try {
    PhotoTexture(photo, {1800, 0, 400, 100}, 0.001);
    FAIL() << "a crop beyond the image was taken";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("texture_crop_px"), std::string::npos) << e.what();
  }
}

TEST(Impairments, ASettingNamesItsKeyWhenItCannotBeUsed) {
  const Scene scene = floor_scene();
  const Scene set = apply_setting(scene, "impairments.right.cy_px=0.75");
  EXPECT_EQ(set.impairments.right.cy_px, 0.75);
  EXPECT_EQ(apply_setting(scene, "rig.baseline_m=0.03").rig.baseline_m, 0.03);
  for (const char* bad : {"impairments.right.cy=1", "impairments.right.gain=0", "rig=3", "=1",
                          "impairments.right.gain"}) {
    try {
      apply_setting(scene, bad);
      ADD_FAILURE() << bad << " was taken";
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("--set ") + bad), std::string::npos)
          << e.what();
    }
  }
  // Written and read back, an impaired scene is the same scene.
  Scene impaired = scene;
  apply_impairment(impaired, "combined=target", STEPGUARD_SHARED_DATA_DIR);
  const Scene back = parse_scene_yaml(scene_to_yaml(impaired));
  EXPECT_EQ(scene_to_yaml(back), scene_to_yaml(impaired));
  EXPECT_EQ(back.impairments.right.k1, impaired.impairments.right.k1);
  EXPECT_EQ(back.impairments.texture_crop_px, impaired.impairments.texture_crop_px);
}

TEST(Impairments, EveryAxisRendersAtEveryLevelAndHasATarget) {
  for (const ImpairmentAxis& axis : impairment_axes()) {
    bool target = false;
    for (const ImpairmentLevel& level : axis.levels) {
      Scene scene = floor_scene();
      const std::string before = scene_to_yaml(scene);
      apply_impairment(scene, axis.name + "=" + level.severity, STEPGUARD_SHARED_DATA_DIR);
      EXPECT_NE(scene_to_yaml(scene), before) << axis.name << " " << level.severity;
      scene.output.max_frames = 1;
      EXPECT_NO_THROW(render_at(scene)) << axis.name << " " << level.severity;
      target = target || level.severity == "target";
    }
    EXPECT_TRUE(target) << axis.name;
  }
  Scene scene = floor_scene();
  EXPECT_THROW(apply_impairment(scene, "no-such-axis=target"), SceneError);
  EXPECT_THROW(apply_impairment(scene, "gain=extreme"), SceneError);
}

}  // namespace
}  // namespace stepguard::scenegen
