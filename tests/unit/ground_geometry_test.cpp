#include "pipeline/geometry/ground_geometry.h"

#include <gtest/gtest.h>

#include "synthetic_disparity.h"

namespace stepguard::ground_geometry_test {
namespace {

TEST(GroundGeometry, DepthFromDisparityIsEquationOne) {
  // Z = f T / d: 500 px * 0.12 m / 60 px = 1 m.
  EXPECT_DOUBLE_EQ(depth_from_disparity(60.0, 500.0, 0.12), 1.0);
  EXPECT_DOUBLE_EQ(depth_from_disparity(30.0, 500.0, 0.12), 2.0);
  EXPECT_EQ(depth_from_disparity(0.0, 500.0, 0.12), 0.0);
  EXPECT_EQ(depth_from_disparity(-3.0, 500.0, 0.12), 0.0);
}

TEST(GroundGeometry, TiltRectificationMatchesHandComputedValues) {
  const RectifiedGeometry g = testing::seed_geometry();
  Mount mount;
  mount.tilt_deg = 30.0;
  // The principal point at Z = 2 m: 2 sin 30 = 1.000 m below, 2 cos 30 = 1.732 m ahead.
  GroundPoint p = ground_point(g.cx_px, g.cy_px, 2.0, g, mount);
  EXPECT_NEAR(p.below_camera_m, 1.0, 1e-9);
  EXPECT_NEAR(p.forward_m, 1.7320508, 1e-6);
  EXPECT_NEAR(p.lateral_m, 0.0, 1e-12);
  // 50 rows below the centre, Z = 1 m: Y = 0.1 m; below = 0.1 cos 30 + sin 30 = 0.586603,
  // forward = cos 30 - 0.1 sin 30 = 0.816025; 100 columns right: X = 0.2 m.
  p = ground_point(g.cx_px + 100.0, g.cy_px + 50.0, 1.0, g, mount);
  EXPECT_NEAR(p.below_camera_m, 0.5866025, 1e-6);
  EXPECT_NEAR(p.forward_m, 0.8160254, 1e-6);
  EXPECT_NEAR(p.lateral_m, 0.2, 1e-12);
  // Untilted camera: the paper's rectified depth is just the Y coordinate.
  mount.tilt_deg = 0.0;
  p = ground_point(g.cx_px, g.cy_px + 100.0, 3.0, g, mount);
  EXPECT_NEAR(p.below_camera_m, 0.6, 1e-9);
  EXPECT_NEAR(p.forward_m, 3.0, 1e-9);
}

TEST(GroundGeometry, SeedMountSeesTheFloorFromPoint62ToOne69) {
  const RectifiedGeometry g = testing::seed_geometry();
  const Mount mount;  // 0.78 m, 38 degrees
  EXPECT_NEAR(floor_distance_for_row(g.size.height - 1, g, mount), 0.62, 0.02);
  EXPECT_NEAR(floor_distance_for_row(0, g, mount), 1.69, 0.04);
  // The optical axis meets the floor at h / tan(38 deg) = 0.998 m: the paper's 1.00 m split
  // between its lower and upper sub-images lies at the image centre.
  EXPECT_NEAR(floor_distance_for_row(g.cy_px, g, mount), 0.78 / std::tan(38.0 * M_PI / 180.0),
              1e-9);
  EXPECT_NEAR(row_for_floor_distance(1.0, g, mount), g.cy_px, 1.0);
  for (double d : {0.7, 1.0, 1.4}) {
    EXPECT_NEAR(floor_distance_for_row(row_for_floor_distance(d, g, mount), g, mount), d, 1e-9);
  }
}

TEST(GroundGeometry, RowsAboveTheHorizonNeverMeetTheFloor) {
  const RectifiedGeometry g = testing::seed_geometry();
  Mount mount;
  mount.tilt_deg = 5.0;
  EXPECT_TRUE(std::isinf(floor_distance_for_row(0, g, mount)));
  EXPECT_TRUE(std::isfinite(floor_distance_for_row(g.size.height - 1, g, mount)));
}

TEST(GroundGeometry, TheFloorsDisparityPlaneIsEquationTwo) {
  // The plane d = au + bv + c of a floor seen from a pitched and rolled mount reproduces the
  // floor's exact disparity at every pixel (robotic-sensing eq. 2).
  const RectifiedGeometry g = testing::seed_geometry();
  Mount mount;
  mount.camera_height_m = 0.9;
  mount.tilt_deg = 33.0;
  mount.roll_deg = 4.0;
  const DisparityPlane plane = floor_disparity_plane(mount, g);
  EXPECT_GT(plane.a, 0.0) << "down leaning to +x puts nearer floor on the right";
  const cv::Mat floor = testing::floor_disparity(g, mount, -1.0, 0.0);
  double worst = 0.0;
  for (int v = 0; v < g.size.height; v += 7) {
    for (int u = 0; u < g.size.width; u += 11) {
      worst = std::max(worst, std::abs(floor.at<short>(v, u) / 16.0 - plane.at(u, v)));
    }
  }
  EXPECT_LT(worst, 0.04);  // the 1/16 px rounding of the synthetic disparity
}

TEST(GroundGeometry, AMountIsRecoveredFromItsFloorPlane) {
  const RectifiedGeometry g = testing::seed_geometry(640, 480);
  for (const Mount& m : {Mount{0.78, 38.0, 0.0}, Mount{0.65, 45.0, -6.0}, Mount{1.2, 20.0, 9.0}}) {
    const auto back = mount_from_disparity_plane(floor_disparity_plane(m, g), g);
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR(back->camera_height_m, m.camera_height_m, 1e-9);
    EXPECT_NEAR(back->tilt_deg, m.tilt_deg, 1e-9);
    EXPECT_NEAR(back->roll_deg, m.roll_deg, 1e-9);
  }
  // A plane whose disparity grows up the image is no floor below the camera.
  DisparityPlane ceiling = floor_disparity_plane(Mount{}, g);
  ceiling.b = -ceiling.b;
  EXPECT_FALSE(mount_from_disparity_plane(ceiling, g).has_value());
  EXPECT_FALSE(mount_from_disparity_plane(DisparityPlane{}, g).has_value());
}

TEST(GroundGeometry, ARolledFloorPointLiesAtTheCameraHeight) {
  const RectifiedGeometry g = testing::seed_geometry();
  Mount mount;
  mount.roll_deg = -7.0;
  const DisparityPlane plane = floor_disparity_plane(mount, g);
  for (const auto& [u, v] :
       {std::pair{10.0, 200.0}, std::pair{300.0, 30.0}, std::pair{160.0, 120.0}}) {
    const double z = depth_from_disparity(plane.at(u, v), g.fx_px, g.baseline_m);
    const GroundPoint p = ground_point(u, v, z, g, mount);
    EXPECT_NEAR(p.below_camera_m, mount.camera_height_m, 1e-9);
    EXPECT_GT(p.forward_m, 0.5);
  }
  // The centre column's floor distance matches the point the ray meets.
  const double v = 180.0;
  const double z = depth_from_disparity(plane.at(g.cx_px, v), g.fx_px, g.baseline_m);
  EXPECT_NEAR(ground_point(g.cx_px, v, z, g, mount).forward_m, floor_distance_for_row(v, g, mount),
              1e-9);
  EXPECT_NEAR(row_for_floor_distance(floor_distance_for_row(v, g, mount), g, mount), v, 1e-9);
}

}  // namespace
}  // namespace stepguard::ground_geometry_test
