#include "pipeline/ground/ground_plane_fitter.h"

#include <gtest/gtest.h>

#include <random>

#include "synthetic_disparity.h"

namespace stepguard::ground_plane_fitter_test {
namespace {

// Points of the floor seen from a mount, sampled at random pixels of the lower image,
// with Gaussian disparity noise; then outliers: obstacle points nearer than the floor.
std::vector<DisparityPoint> floor_points(const RectifiedGeometry& g, const Mount& mount,
                                         int floor_count, int outlier_count, double noise_px,
                                         unsigned seed = 1) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> column(0.0F, static_cast<float>(g.size.width - 1));
  std::uniform_real_distribution<float> row(static_cast<float>(g.size.height / 3),
                                            static_cast<float>(g.size.height - 1));
  std::normal_distribution<double> noise(0.0, noise_px);
  const DisparityPlane plane = floor_disparity_plane(mount, g);
  std::vector<DisparityPoint> points;
  for (int i = 0; i < floor_count; ++i) {
    const float u = column(random), v = row(random);
    points.push_back({u, v, static_cast<float>(plane.at(u, v) + noise(random))});
  }
  std::uniform_real_distribution<double> nearer(1.15, 2.0);  // obstacles: 15-100 % nearer
  for (int i = 0; i < outlier_count; ++i) {
    const float u = column(random), v = row(random);
    points.push_back({u, v, static_cast<float>(plane.at(u, v) * nearer(random))});
  }
  std::shuffle(points.begin(), points.end(), random);
  return points;
}

TEST(GroundFit, SampleCountIsEquationThree) {
  // The paper: 75 % contamination, samples of 3, 99 % confidence: "around 300".
  EXPECT_EQ(ransac_sample_count(0.75, 3, 0.99), 293);
  EXPECT_EQ(ransac_sample_count(0.5, 3, 0.99), 35);
  EXPECT_EQ(ransac_sample_count(0.0, 3, 0.99), 1);
}

TEST(GroundFit, RecoversAKnownFloorThroughObstacles) {
  const RectifiedGeometry g = testing::seed_geometry();
  const Mount truth{0.80, 35.0, 3.0};
  GroundPlaneFitter fitter(GroundFitParams{}, g, Mount{});
  for (const int outliers : {0, 300, 900}) {  // 0 %, 33 %, 60 % contamination
    const auto points = floor_points(g, truth, 600, outliers, 0.15);
    const GroundFit& fit = fitter.fit_points(points);
    ASSERT_TRUE(fit.found) << outliers << ": " << to_string(fit.refusal);
    EXPECT_NEAR(fit.mount.camera_height_m, truth.camera_height_m, 0.005) << outliers;
    EXPECT_NEAR(fit.mount.tilt_deg, truth.tilt_deg, 0.3) << outliers;
    EXPECT_NEAR(fit.mount.roll_deg, truth.roll_deg, 0.3) << outliers;
    EXPECT_NEAR(fit.inlier_share, 600.0 / (600 + outliers), 0.03) << outliers;
    EXPECT_LT(fit.rms_residual_m, 0.01);
    EXPECT_LE(fit.samples, ransac_sample_count(0.75, 3, 0.99));
  }
}

TEST(GroundFit, TooFewPointsIsNoFit) {
  const RectifiedGeometry g = testing::seed_geometry();
  GroundPlaneFitter fitter(GroundFitParams{}, g, Mount{});
  const GroundFit& fit = fitter.fit_points(floor_points(g, Mount{}, 20, 0, 0.1));
  EXPECT_FALSE(fit.found);
  EXPECT_EQ(fit.refusal, GroundFitRefusal::kTooFewPoints);
  EXPECT_EQ(fitter.fit_points({}).refusal, GroundFitRefusal::kTooFewPoints);
}

TEST(GroundFit, AWallIsNotAFloor) {
  // Every point on a wall 1.5 m ahead, facing the camera: a perfect plane of disparity,
  // and no floor.
  const RectifiedGeometry g = testing::seed_geometry();
  std::mt19937 random(3);
  std::uniform_real_distribution<float> column(0.0F, 319.0F), row(0.0F, 239.0F);
  std::normal_distribution<float> noise(0.0F, 0.1F);
  std::vector<DisparityPoint> wall;
  for (int i = 0; i < 500; ++i) {
    wall.push_back({column(random), row(random),
                    static_cast<float>(g.fx_px * g.baseline_m / 1.5) + noise(random)});
  }
  GroundPlaneFitter fitter(GroundFitParams{}, g, Mount{});
  const GroundFit& fit = fitter.fit_points(wall);
  EXPECT_FALSE(fit.found);
  EXPECT_EQ(fit.refusal, GroundFitRefusal::kNotAFloor);
}

TEST(GroundFit, TheLevelBelowACurbIsNotTheUsersFloor) {
  const RectifiedGeometry g = testing::seed_geometry();
  const Mount user;
  Mount below = user;
  below.camera_height_m += 0.12;
  GroundPlaneFitter fitter(GroundFitParams{}, g, user);
  // Mostly the lower floor (the user right at the edge): the plane found is refused.
  auto points = floor_points(g, below, 500, 0, 0.1, 4);
  const auto near = floor_points(g, user, 150, 0, 0.1, 5);
  points.insert(points.end(), near.begin(), near.end());
  const GroundFit& lower = fitter.fit_points(points);
  EXPECT_FALSE(lower.found);
  EXPECT_EQ(lower.refusal, GroundFitRefusal::kNotAFloor);
  EXPECT_NEAR(lower.mount.camera_height_m, below.camera_height_m, 0.01);
  // Mostly the user's floor: that is the fit.
  auto mixed = floor_points(g, user, 500, 0, 0.1, 6);
  const auto far = floor_points(g, below, 200, 0, 0.1, 7);
  mixed.insert(mixed.end(), far.begin(), far.end());
  const GroundFit& fit = fitter.fit_points(mixed);
  ASSERT_TRUE(fit.found);
  EXPECT_NEAR(fit.mount.camera_height_m, user.camera_height_m, 0.005);
}

TEST(GroundFit, ThinSupportIsNoFit) {
  const RectifiedGeometry g = testing::seed_geometry();
  GroundPlaneFitter fitter(GroundFitParams{}, g, Mount{});
  // 20 % floor among scattered points: no plane holds the 35 % the fit needs.
  const GroundFit& fit = fitter.fit_points(floor_points(g, Mount{}, 100, 400, 0.1, 8));
  EXPECT_FALSE(fit.found);
  EXPECT_EQ(fit.refusal, GroundFitRefusal::kThinSupport);
}

TEST(GroundFit, FitsTheFloorOfADisparityImage) {
  const RectifiedGeometry g = testing::seed_geometry();
  const Mount truth{0.765, 41.0, -4.0};
  const cv::Mat disparity = testing::floor_disparity(g, truth, -1.0, 0.0);
  GroundPlaneFitter fitter(GroundFitParams{}, g, Mount{});
  const GroundFit& fit = fitter.fit(disparity, cv::Rect(0, 0, 320, 240), 16, Mount{});
  ASSERT_TRUE(fit.found) << to_string(fit.refusal);
  EXPECT_LE(fit.points, GroundFitParams{}.max_points);
  EXPECT_GT(fit.points, GroundFitParams{}.max_points / 2);
  EXPECT_NEAR(fit.mount.camera_height_m, truth.camera_height_m, 0.003);
  EXPECT_NEAR(fit.mount.tilt_deg, truth.tilt_deg, 0.1);
  EXPECT_NEAR(fit.mount.roll_deg, truth.roll_deg, 0.1);
  // Only rows of floor nearer than region_distance_m were sampled.
  const double top = row_for_floor_distance(GroundFitParams{}.region_distance_m, g, Mount{});
  for (const DisparityPoint& p : fitter.points()) {
    ASSERT_GE(p.v, top);
  }
}

}  // namespace
}  // namespace stepguard::ground_plane_fitter_test
