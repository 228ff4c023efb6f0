// The drop-off classifier's corridor (dropoff.corridor_half_width_m): a wide view (a depth
// camera's 90 degrees) sees the floor far to either side of the user's path; a drop there
// is not in the way, one in the path still is.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "pipeline/geometry/ground_geometry.h"
#include "pipeline/hazards/dropoff_classifier.h"

namespace stepguard::dropoff_corridor_test {
namespace {

// 320x240 at 160 px: 90 degrees across, 74 down; a Kinect-like mount, 0.58 m up and 27
// degrees down (the real staircase frames of ../shared/data/real/kinect2-stairs).
RectifiedGeometry wide_geometry() {
  RectifiedGeometry g;
  g.size = cv::Size(320, 240);
  g.fx_px = g.fy_px = 160.0;
  g.cx_px = 159.5;
  g.cy_px = 119.5;
  g.baseline_m = 0.12;
  return g;
}

Mount wide_mount() {
  Mount m;
  m.camera_height_m = 0.58;
  m.tilt_deg = 27.0;
  return m;
}

// Exact disparity (1/16 px) of a flat floor whose part from forward_m on, between lateral
// lateral0_m and lateral1_m (positive right), lies drop_m lower.
cv::Mat floor_with_drop(const RectifiedGeometry& g, const Mount& mount, double forward_m,
                        double lateral0_m, double lateral1_m, double drop_m) {
  cv::Mat d(g.size, CV_16SC1, cv::Scalar(-16));
  const cv::Vec3d down = floor_down(mount);
  const cv::Vec3d forward = cv::normalize(cv::Vec3d(0.0, 0.0, 1.0) - down[2] * down);
  const cv::Vec3d lateral = down.cross(forward);
  for (int v = 0; v < g.size.height; ++v) {
    for (int u = 0; u < g.size.width; ++u) {
      const cv::Vec3d ray((u - g.cx_px) / g.fx_px, (v - g.cy_px) / g.fy_px, 1.0);
      const double n_r = down.dot(ray);
      if (n_r <= 0.0) {
        continue;
      }
      double z = mount.camera_height_m / n_r;  // the floor's depth along the axis
      const double f = z * forward.dot(ray), l = z * lateral.dot(ray);
      if (f >= forward_m && l >= lateral0_m && l <= lateral1_m) {
        z = (mount.camera_height_m + drop_m) / n_r;
      }
      d.at<short>(v, u) = static_cast<short>(std::lround(g.fx_px * g.baseline_m / z * 16.0));
    }
  }
  return d;
}

DropOffState classify(const cv::Mat& disparity, double corridor_half_width_m) {
  DropOffParams params;
  params.corridor_half_width_m = corridor_half_width_m;
  DropOffClassifier classifier(params, wide_geometry(), wide_mount());
  return classifier.classify(disparity, cv::Rect(0, 0, 320, 240), 1).state;
}

TEST(DropOffCorridor, ADropBesideThePathIsNotInTheWay) {
  const RectifiedGeometry g = wide_geometry();
  // The floor 7 cm lower from 1.3 m on, 0.8 m and more to the right: the whole view says
  // warning, the path (0.5 m either side) safe.
  const cv::Mat beside = floor_with_drop(g, wide_mount(), 1.3, 0.8, 10.0, 0.07);
  EXPECT_EQ(classify(beside, 10.0), DropOffState::kWarning);
  EXPECT_EQ(classify(beside, 0.5), DropOffState::kSafe);
  // The same drop across the path is a warning, and a danger nearer than 1 m.
  EXPECT_EQ(classify(floor_with_drop(g, wide_mount(), 1.3, -0.3, 0.3, 0.07), 0.5),
            DropOffState::kWarning);
  EXPECT_EQ(classify(floor_with_drop(g, wide_mount(), 0.8, -10.0, 10.0, 0.07), 0.5),
            DropOffState::kDanger);
  // A flat floor is safe either way.
  const cv::Mat flat = floor_with_drop(g, wide_mount(), 100.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(classify(flat, 0.5), DropOffState::kSafe);
  EXPECT_EQ(classify(flat, 10.0), DropOffState::kSafe);
}

TEST(DropOffCorridor, TheCorridorFollowsARolledFloor) {
  // Rolled 10 degrees, the path's columns move across the image: a drop beside it stays
  // outside, one in it inside.
  Mount rolled = wide_mount();
  rolled.roll_deg = 10.0;
  const RectifiedGeometry g = wide_geometry();
  DropOffParams params;
  DropOffClassifier classifier(params, g, rolled);
  const cv::Rect all(0, 0, 320, 240);
  EXPECT_EQ(classifier.classify(floor_with_drop(g, rolled, 1.3, 0.8, 10.0, 0.07), all, 1).state,
            DropOffState::kSafe);
  EXPECT_EQ(classifier.classify(floor_with_drop(g, rolled, 1.3, -10.0, -0.8, 0.07), all, 1).state,
            DropOffState::kSafe);
  EXPECT_EQ(classifier.classify(floor_with_drop(g, rolled, 1.3, -0.3, 0.3, 0.07), all, 1).state,
            DropOffState::kWarning);
}

}  // namespace
}  // namespace stepguard::dropoff_corridor_test
