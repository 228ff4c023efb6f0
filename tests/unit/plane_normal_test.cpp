#include "pipeline/geometry/plane_normal.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

namespace stepguard::plane_normal_test {
namespace {

// The covariance of points (f, l, h), as the staircase detector sums them per cell.
PlaneNormal normal_of(const std::vector<std::array<double, 3>>& points) {
  double m[3] = {0, 0, 0};
  for (const auto& p : points) {
    for (int i = 0; i < 3; ++i) {
      m[i] += p[static_cast<std::size_t>(i)] / static_cast<double>(points.size());
    }
  }
  double c[3][3] = {};
  for (const auto& p : points) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        c[i][j] += (p[static_cast<std::size_t>(i)] - m[i]) *
                   (p[static_cast<std::size_t>(j)] - m[j]) / static_cast<double>(points.size());
      }
    }
  }
  return plane_normal(c[0][0], c[0][1], c[0][2], c[1][1], c[1][2], c[2][2]);
}

// A 4 x 4 cm patch of a plane through the origin spanned by u and v, with a little
// deterministic roughness along its normal.
std::vector<std::array<double, 3>> patch(std::array<double, 3> u, std::array<double, 3> v,
                                         std::array<double, 3> n, double rough_m) {
  std::vector<std::array<double, 3>> points;
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) {
      const double a = 0.005 * i, b = 0.005 * j, r = rough_m * (((i * 7 + j * 3) % 5) - 2) / 2.0;
      points.push_back({a * u[0] + b * v[0] + r * n[0], a * u[1] + b * v[1] + r * n[1],
                        a * u[2] + b * v[2] + r * n[2]});
    }
  }
  return points;
}

TEST(PlaneNormal, TellsATreadAWallAndASlopeApartAndHowFlatEachIs) {
  const PlaneNormal tread = normal_of(patch({1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0.001));
  EXPECT_NEAR(tread.n_h, 1.0, 1e-3);  // the roughness tilts it a little
  EXPECT_LT(tread.off_plane_var, 1e-6);
  EXPECT_GT(tread.middle_var, 1e-5);
  // A riser facing the user: its height is no function of its ground position.
  const PlaneNormal riser = normal_of(patch({0, 1, 0}, {0, 0, 1}, {1, 0, 0}, 0.001));
  EXPECT_NEAR(riser.n_h, 0.0, 0.01);
  EXPECT_NEAR(std::abs(riser.n_f), 1.0, 1e-3);
  // A 30 degree ramp up ahead.
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  const PlaneNormal ramp = normal_of(patch({c, 0, s}, {0, 1, 0}, {-s, 0, c}, 0.0));
  EXPECT_NEAR(ramp.n_h, c, 1e-6);
  EXPECT_NEAR(ramp.n_f, -s, 1e-6);
  // Rough: the variance off the plane grows with the roughness.
  EXPECT_GT(normal_of(patch({1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0.02)).off_plane_var,
            100 * tread.off_plane_var);
}

}  // namespace
}  // namespace stepguard::plane_normal_test
