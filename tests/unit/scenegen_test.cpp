#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/replay_source.h"
#include "pipeline/geometry/ground_geometry.h"
#include "tools/scenegen/labels.h"
#include "tools/scenegen/motion.h"
#include "tools/scenegen/presets.h"
#include "tools/scenegen/render.h"
#include "tools/scenegen/scene_yaml.h"
#include "tools/scenegen/sequence.h"

namespace stepguard::scenegen {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

// Horizontal distance from the camera's foot point to where pixel (u, v) meets the terrain.
double floor_distance(const Renderer& renderer, const CameraPose& pose, double u, double v) {
  const Hit hit = renderer.cast_pixel(pose, u, v);
  EXPECT_EQ(hit.surface, Surface::kTread);
  return std::hypot(hit.point.x - pose.position.x, hit.point.z - pose.position.z);
}

// A general profile edge: the floor changes by each (s, dh) beyond z_m.
Edge profile_edge(double z_m, std::vector<ProfileStep> steps, double yaw_deg = 0.0) {
  Edge edge;
  edge.kind = EdgeKind::kProfile;
  edge.z_m = z_m;
  edge.yaw_deg = yaw_deg;
  edge.profile = std::move(steps);
  return edge;
}

// The ray met `surface` at height y and forward position z.
void expect_hit(const Hit& hit, Surface surface, double y, double z) {
  EXPECT_EQ(hit.surface, surface);
  EXPECT_NEAR(hit.point.y, y, 1e-9);
  EXPECT_NEAR(hit.point.z, z, 1e-9);
}

std::vector<std::string> read_lines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
  }
  return lines;
}

// A fresh directory under /tmp, removed at the end of the test.
struct TempDir {
  std::string pattern = "/tmp/scenegen_test_XXXXXX";
  fs::path path = mkdtemp(pattern.data());
  ~TempDir() { fs::remove_all(path, ec); }
  std::error_code ec;
};

TEST(ScenegenGeometry, DefaultMountSeesThePapersFloorRange) {
  Scene scene = preset("flat-floor");
  const Renderer renderer(scene);
  const CameraPose pose = renderer.pose_at(0.0, 0.0);
  EXPECT_DOUBLE_EQ(pose.position.y, 0.78);
  const double u = scene.rig.cx();
  const double nearest = floor_distance(renderer, pose, u, scene.rig.height - 1);
  const double farthest = floor_distance(renderer, pose, u, 0);
  std::printf("default mount sees the floor from %.3f m to %.3f m\n", nearest, farthest);
  EXPECT_NEAR(nearest, 0.62, 0.02);
  EXPECT_NEAR(farthest, 1.69, 0.03);
  // The image's middle row is the paper's danger/warning split, about 1.00 m.
  EXPECT_NEAR(floor_distance(renderer, pose, u, scene.rig.cy()), 1.0, 0.01);

  // Half the resolution with the focal length scaled: the same floor range.
  set_resolution(scene, 320, 240);
  EXPECT_DOUBLE_EQ(scene.rig.focal_px, 500.0);
  const Renderer small(scene);
  EXPECT_NEAR(floor_distance(small, pose, small.scene().rig.cx(), 239), nearest, 0.005);
  EXPECT_NEAR(floor_distance(small, pose, small.scene().rig.cx(), 0), farthest, 0.01);
}

TEST(ScenegenGeometry, FlatFloorDisparityIsAnalytic) {
  Scene scene = preset("flat-floor");
  scene.render.supersample = 1;
  const Renderer renderer(scene);
  const StereoPair pair = renderer.render(renderer.pose_at(0.0, 2.0));
  ASSERT_EQ(pair.disparity.type(), CV_32F);
  ASSERT_EQ(pair.left.type(), CV_8U);
  ASSERT_EQ(pair.left.size(), cv::Size(640, 480));
  const Rig& rig = scene.rig;
  const double theta = rig.tilt_deg * kPi / 180.0;
  double worst = 0.0;
  for (int v = 0; v < rig.height; v += 7) {
    // On a floor h below the camera, Z = h / (sin(theta) + cos(theta) (v - cy) / f).
    const double expected = rig.focal_px * rig.baseline_m *
                            (std::sin(theta) + std::cos(theta) * (v - rig.cy()) / rig.focal_px) /
                            rig.camera_height_m;
    for (int u = 0; u < rig.width; u += 13) {
      worst =
          std::max(worst, std::abs(static_cast<double>(pair.disparity.at<float>(v, u)) - expected));
    }
  }
  EXPECT_LT(worst, 1e-3);
  // Bottom row: Z is about 0.97 m, d = f B / Z about 123 px.
  EXPECT_NEAR(pair.disparity.at<float>(479, 320), 123.7, 0.5);
}

TEST(ScenegenGeometry, RayPastADescendingEdgeHitsTheLowerFloor) {
  const Terrain terrain({curb(1.2, 0.12)});
  const Vec3 eye{0.0, 0.78, 0.0};
  // Aimed at the upper floor just short of the edge: hits it there.
  expect_hit(terrain.cast(eye, {0.0, -0.78, 1.15}), Surface::kTread, 0.0, 1.15);
  // Aimed just beyond it: passes over the edge and lands on the lower floor, farther on.
  Hit hit = terrain.cast(eye, {0.0, -0.78, 1.25});
  expect_hit(hit, Surface::kTread, -0.12, 1.25 * 0.90 / 0.78);
  EXPECT_NEAR(hit.t, 0.90 / 0.78, 1e-9);

  // A staircase: a ray steeper than the nosing line lands on the tread it reaches.
  const Terrain steps({stairs(1.0, 0.17, 0.28, 4)});
  // y = 0.78 - t, z = 1.5 t would meet tread k (y = -0.17 k, z up to 1 + 0.28 k) at
  // z = 1.425, 1.68, 1.935: each beyond its tread, so it lands on the lower floor at -0.68.
  expect_hit(steps.cast(eye, {0.0, -1.0, 1.5}), Surface::kTread, -0.68, 1.5 * 1.46);
  // Steeper, it reaches y = -0.17 at z = 1.235, on the first tread.
  expect_hit(steps.cast(eye, {0.0, -1.0, 1.3}), Surface::kTread, -0.17, 1.3 * 0.95);

  // An edge rotated 30 degrees: at x = 0.5 the line is 0.5 tan(30) nearer.
  const Terrain angled({curb(2.0, 0.10, 30.0)});
  EXPECT_DOUBLE_EQ(angled.height_at(0.5, 2.0 - 0.5 * std::tan(kPi / 6) - 0.01), 0.0);
  EXPECT_DOUBLE_EQ(angled.height_at(0.5, 2.0 - 0.5 * std::tan(kPi / 6) + 0.01), -0.10);
  hit = angled.cast({0.5, 0.78, 0.0}, {0.0, -0.78, 1.9});  // beyond the line at x = 0.5
  expect_hit(hit, Surface::kTread, -0.10, 1.9 * 0.88 / 0.78);
}

TEST(ScenegenGeometry, AscendingRiserFacesAreHit) {
  const Terrain terrain({profile_edge(1.2, {{0.0, 0.10}})});
  const Hit hit = terrain.cast({0.0, 0.78, 0.0}, {0.0, -0.78, 1.25});
  expect_hit(hit, Surface::kRiser, 0.78 - 0.78 * 1.2 / 1.25, 1.2);
  EXPECT_NEAR(hit.riser_u, 0.0, 1e-9);
  // A ray that lands short of it hits the floor.
  EXPECT_EQ(terrain.cast({0.0, 0.78, 0.0}, {0.0, -0.78, 1.1}).surface, Surface::kTread);

  // Looking back at a curb from below it: the curb's face is a rise along the ray.
  const Terrain curb_terrain({curb(1.2, 0.12)});
  expect_hit(curb_terrain.cast({0.0, 0.2, 2.0}, {0.0, -0.3, -1.0}), Surface::kRiser, -0.04, 1.2);
  // Higher, the same ray direction clears the edge and lands on the upper floor.
  expect_hit(curb_terrain.cast({0.0, 0.2, 2.0}, {0.0, -0.1, -1.0}), Surface::kTread, 0.0, 0.0);
}

TEST(ScenegenGeometry, ExactCastAgreesWithFineMarchingOverCrossingEdges) {
  // Edges at different angles, drops and a rise, crossed forwards, backwards and sideways.
  const Terrain terrain({curb(1.0, 0.10), curb(1.3, 0.08, 25.0),
                         profile_edge(1.6, {{0.0, 0.15}, {0.25, -0.05}}, -15.0),
                         stairs(2.0, 0.10, 0.2, 3, 10.0)});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  constexpr double kDt = 2e-4;
  int risers = 0;
  for (int i = 0; i < 150; ++i) {
    const Vec3 o{unit(rng) - 0.5, 0.5 + 0.4 * unit(rng), 3.0 * unit(rng)};
    const double yaw = 2.0 * kPi * unit(rng);
    const double pitch = 0.25 + 0.8 * unit(rng);
    const Vec3 d{std::cos(pitch) * std::sin(yaw), -std::sin(pitch),
                 std::cos(pitch) * std::cos(yaw)};
    double first = -1.0;
    for (double t = 0.0; t < 8.0; t += kDt) {
      if (o.y + t * d.y < terrain.height_at(o.x + t * d.x, o.z + t * d.z)) {
        first = t;
        break;
      }
    }
    ASSERT_GT(first, 0.0);
    const Hit hit = terrain.cast(o, d);
    ASSERT_NE(hit.surface, Surface::kNone) << "ray " << i;
    EXPECT_GE(hit.t, first - kDt - 1e-9) << "ray " << i;
    EXPECT_LE(hit.t, first + 1e-9) << "ray " << i;
    risers += hit.surface == Surface::kRiser ? 1 : 0;
  }
  EXPECT_GT(risers, 0);  // some rays met a vertical face
}

TEST(ScenegenGeometry, RigDropsWithTheFloorItStandsOn) {
  Scene scene;
  scene.edges = {curb(5.0, 0.12)};
  const Renderer renderer(scene);
  EXPECT_DOUBLE_EQ(renderer.pose_at(0.0, 4.99).position.y, 0.78);
  EXPECT_DOUBLE_EQ(renderer.pose_at(0.0, 5.0).position.y, 0.78);  // the edge is the near side
  EXPECT_NEAR(renderer.pose_at(0.0, 5.01).position.y, 0.66, 1e-12);
}

TEST(ScenegenLabels, BandBoundaries) {
  const LabelBands bands;
  EXPECT_EQ(classify(0.0, bands), Label::kDanger);
  EXPECT_EQ(classify(0.999, bands), Label::kDanger);
  EXPECT_EQ(classify(1.0, bands), Label::kWarning);
  EXPECT_EQ(classify(1.689, bands), Label::kWarning);
  EXPECT_EQ(classify(1.69, bands), Label::kSafe);
  EXPECT_EQ(classify(std::nullopt, bands), Label::kSafe);
  const LabelBands wide{.danger_m = 1.5, .warning_m = 2.5};
  EXPECT_EQ(classify(1.2, wide), Label::kDanger);
  EXPECT_EQ(classify(2.0, wide), Label::kWarning);
  EXPECT_EQ(to_string(Label::kWarning), "warning");
}

TEST(ScenegenLabels, EdgesBehindTheCameraAreIgnored) {
  const Terrain terrain({curb(5.0, 0.12), stairs(9.0, 0.17, 0.28, 3)});
  EXPECT_NEAR(*terrain.nearest_drop_ahead(0.0, 4.0, 0.3), 1.0, 1e-12);
  EXPECT_NEAR(*terrain.nearest_drop_ahead(0.0, 5.0, 0.3), 0.0, 1e-12);
  // Once crossed, the curb is behind: the staircase is the nearest drop.
  EXPECT_NEAR(*terrain.nearest_drop_ahead(0.0, 5.01, 0.3), 3.99, 1e-12);
  // Past the first riser of the stairs, the next riser counts.
  EXPECT_NEAR(*terrain.nearest_drop_ahead(0.0, 9.1, 0.3), 0.18, 1e-12);
  EXPECT_FALSE(terrain.nearest_drop_ahead(0.0, 9.6, 0.3).has_value());
  // A rise is not a drop.
  EXPECT_FALSE(Terrain({profile_edge(2.0, {{0.0, 0.15}})}).nearest_drop_ahead(0.0, 1.0, 0.3));
}

TEST(ScenegenLabels, AngledEdgeIsAsNearAsItsNearestPointAcrossTheRollator) {
  const Terrain terrain({curb(5.0, 0.12, 30.0)});
  const double expected = 1.0 - 0.3 * std::tan(kPi / 6);
  EXPECT_NEAR(*terrain.nearest_drop_ahead(0.0, 4.0, 0.3), expected, 1e-9);
  EXPECT_EQ(classify(terrain.nearest_drop_ahead(0.0, 4.0, 0.3), LabelBands{}), Label::kDanger);
  // Straddling the line (ahead at the centre, crossed on one side): distance 0.
  EXPECT_NEAR(*terrain.nearest_drop_ahead(0.0, 4.95, 0.3), 0.0, 1e-12);
  // Walking off-centre shifts the line: at x = 0.5 it lies 0.5 tan(30) nearer.
  EXPECT_NEAR(*terrain.nearest_drop_ahead(0.5, 3.0, 0.3), 2.0 - 0.8 * std::tan(kPi / 6), 1e-9);
}

TEST(ScenegenLabels, WalkStopsStandsAndWalksOn) {
  const Walk walk{.start_z_m = 1.0, .speed_mps = 0.5, .stop_at_z_m = 2.0, .stand_s = 3.0};
  EXPECT_DOUBLE_EQ(walk_z_at(walk, 1.0), 1.5);
  EXPECT_DOUBLE_EQ(walk_z_at(walk, 2.0), 2.0);
  EXPECT_DOUBLE_EQ(walk_z_at(walk, 4.9), 2.0);
  EXPECT_DOUBLE_EQ(walk_z_at(walk, 6.0), 2.5);
}

std::vector<Label> label_runs(const Scene& scene) {
  std::vector<Label> runs;
  for (const FrameTruth& frame : walk_truth(scene)) {
    if (runs.empty() || runs.back() != frame.label) {
      runs.push_back(frame.label);
    }
  }
  return runs;
}

TEST(ScenegenPresets, DemoWalkGoesThroughTheExpectedLabels) {
  const Scene scene = preset("demo-walk");
  const std::vector<Label> expected{Label::kSafe, Label::kWarning, Label::kDanger,
                                    Label::kSafe, Label::kWarning, Label::kDanger};
  EXPECT_EQ(label_runs(scene), expected);
  const std::vector<FrameTruth> truth = walk_truth(scene);
  EXPECT_NEAR(static_cast<double>(truth.size()) / scene.rig.rate_hz, 24.6, 0.06);
  // It ends standing 0.4 m before the stairs.
  EXPECT_NEAR(*truth.back().edge_distance_m, 0.4, 1e-9);
  EXPECT_EQ(truth[1].t_ns - truth[0].t_ns, 50000000);
  EXPECT_EQ(truth[0].t_ns, 1600000000000000000);
}

TEST(ScenegenPresets, EveryPresetIsValidShortAndLabelled) {
  const std::vector<std::string> names = preset_names();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const Scene scene = preset(name);
    EXPECT_EQ(scene.name, name);
    EXPECT_NO_THROW(validate(scene));
    if (!name.starts_with("demo-walk")) {
      EXPECT_GE(scene.walk.duration_s, 8.0);
      EXPECT_LE(scene.walk.duration_s, 15.0);
    }
    const std::vector<Label> runs = label_runs(scene);
    if (name.starts_with("flat-floor")) {
      EXPECT_EQ(runs, std::vector<Label>{Label::kSafe});
    } else {
      EXPECT_NE(std::find(runs.begin(), runs.end(), Label::kDanger), runs.end());
    }
  }
  EXPECT_DOUBLE_EQ(preset("curb-4cm").edges.at(0).drop_m, 0.04);
  EXPECT_DOUBLE_EQ(preset("curb-18cm").edges.at(0).drop_m, 0.18);
  EXPECT_DOUBLE_EQ(preset("angled-curb-30deg").edges.at(0).yaw_deg, 30.0);
  EXPECT_DOUBLE_EQ(preset("noisy-stairs").render.noise_sigma, 4.0);
  EXPECT_FALSE(preset("low-texture-stairs").render.low_texture.empty());
  EXPECT_THROW(preset("no-such-preset"), SceneError);
  // A walking variant is its base scene, carried with motion.
  const Scene still = preset("curb-12cm"), walking = preset("curb-12cm-walking");
  EXPECT_EQ(walking.edges.at(0).drop_m, still.edges.at(0).drop_m);
  EXPECT_EQ(still.motion.pitch_amplitude_deg, 0.0);
  EXPECT_EQ(walking.motion.pitch_amplitude_deg, 5.0);
  EXPECT_EQ(label_runs(walking), label_runs(still));
}

TEST(ScenegenMotion, TheRigPitchesRollsAndBobsOnlyWhileWalking) {
  Scene scene = preset("curb-12cm-walking");  // walks, stands 2 s at 4 m, walks on
  double max_tilt = 0.0, max_roll = 0.0, max_bob = 0.0, standing_motion = 0.0;
  for (double t = 0.0; t < scene.walk.duration_s; t += 0.01) {
    const MotionOffset m = motion_at(scene, t);
    const bool standing = t > 4.6 && t < 5.4;  // well inside the 4.0-6.0 s stand
    if (standing) {
      standing_motion = std::max({standing_motion, std::abs(m.tilt_deg), std::abs(m.roll_deg)});
    } else {
      max_tilt = std::max(max_tilt, std::abs(m.tilt_deg));
      max_roll = std::max(max_roll, std::abs(m.roll_deg));
      max_bob = std::max(max_bob, std::abs(m.height_m));
    }
  }
  EXPECT_GT(max_tilt, 5.0);  // the stride's 5 degrees, plus a bump
  EXPECT_LE(max_tilt, 7.0 + 1e-9);
  EXPECT_NEAR(max_roll, 2.0, 0.01);
  EXPECT_NEAR(max_bob, 0.015, 0.001);
  EXPECT_EQ(standing_motion, 0.0);
}

TEST(ScenegenMotion, ARecordedTraceIsReplayedLoopingAndBadRowsAreNamed) {
  const fs::path dir = fs::path(::testing::TempDir()) / "stepguard-motion-trace";
  fs::create_directories(dir);
  {
    std::ofstream trace(dir / "rig.csv");
    trace << "# t_s,tilt_deg,roll_deg\n0.0,0.0,0.0\n0.5,4.0,-2.0\n1.0,0.0,0.0\n";
    std::ofstream scene(dir / "scene.yaml");
    scene << "preset: flat-floor\nmotion:\n  trace_csv: rig.csv\n";
  }
  const Scene scene = load_scene_yaml((dir / "scene.yaml").string());
  ASSERT_EQ(scene.motion.trace.size(), 3u);
  EXPECT_NEAR(motion_at(scene, 2.25).tilt_deg, 2.0, 1e-9);  // looped: 0.25 s into the trace
  EXPECT_NEAR(motion_at(scene, 2.5).roll_deg, -2.0, 1e-9);
  EXPECT_EQ(motion_at(scene, 2.0).tilt_deg, 0.0);
  {
    std::ofstream bad(dir / "rig.csv");
    bad << "0.0,0.0,0.0\n0.5,four,0.0\n";
  }
  try {
    load_scene_yaml((dir / "scene.yaml").string());
    ADD_FAILURE() << "a bad trace row loaded";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("rig.csv:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("scene.yaml:3"), std::string::npos) << e.what();
  }
}

TEST(ScenegenMotion, APitchedRolledRigSeesTheFloorThePipelineExpects) {
  // The renderer's ground truth for a rig pitched 4 degrees further down and rolled 3
  // degrees equals the floor disparity plane the pipeline computes for that mount: the
  // two use one convention for tilt and roll.
  Scene scene = preset("flat-floor");
  set_resolution(scene, 320, 240);
  const Renderer renderer(scene);
  CameraPose pose = renderer.pose_at(0.0, 1.0);
  pose.tilt_deg += 4.0;
  pose.roll_deg = 3.0;
  const StereoPair pair = renderer.render(pose);
  RectifiedGeometry g;
  g.size = cv::Size(scene.rig.width, scene.rig.height);
  g.fx_px = g.fy_px = scene.rig.focal_px;
  g.cx_px = scene.rig.cx();
  g.cy_px = scene.rig.cy();
  g.baseline_m = scene.rig.baseline_m;
  const DisparityPlane plane =
      floor_disparity_plane(Mount{scene.rig.camera_height_m, pose.tilt_deg, pose.roll_deg}, g);
  double worst = 0.0;
  for (int v = 0; v < g.size.height; v += 5) {
    for (int u = 0; u < g.size.width; u += 5) {
      worst = std::max(worst, std::abs(double{pair.disparity.at<float>(v, u)} - plane.at(u, v)));
    }
  }
  EXPECT_LT(worst, 1e-3);
  // And the right image is the left one seen from baseline_m along the rolled x axis: a
  // textured floor matched with the plane's disparity lines up.
  double diff = 0.0;
  int n = 0;
  for (int v = 40; v < g.size.height - 10; v += 3) {
    for (int u = 60; u < g.size.width - 10; u += 3) {
      const double d = plane.at(u, v);
      const int ur = static_cast<int>(std::lround(u - d));
      if (ur >= 0) {
        diff += std::abs(int{pair.left.at<std::uint8_t>(v, u)} -
                         int{pair.right.at<std::uint8_t>(v, ur)});
        ++n;
      }
    }
  }
  EXPECT_LT(diff / n, 6.0);
}

TEST(ScenegenRender, SameSeedSameImagesAndRegionsApply) {
  Scene scene = preset("noisy-stairs");
  set_resolution(scene, 160, 120);
  const Renderer renderer(scene);
  const CameraPose pose = renderer.pose_at(0.0, 4.0);
  const StereoPair a = renderer.render(pose, 3);
  const StereoPair b = Renderer(scene).render(pose, 3);
  EXPECT_EQ(cv::norm(a.left, b.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.right, b.right, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.left, renderer.render(pose, 4).left, cv::NORM_L1), 0.0);
  scene.seed = 2;
  EXPECT_GT(cv::norm(a.left, Renderer(scene).render(pose, 3).left, cv::NORM_L1), 0.0);

  // Over-exposure saturates; a low-texture region is flatter than its surroundings.
  Scene plain = preset("flat-floor");
  set_resolution(plain, 160, 120);
  plain.render.overexposed.push_back({RegionSpace::kImage, 0.0, 0.25, 0.0, 0.25, 0.0});
  plain.render.low_texture.push_back({RegionSpace::kImage, 0.5, 1.0, 0.5, 1.0, 0.1});
  const StereoPair c = Renderer(plain).render(CameraPose{{0.0, 0.78, 0.0}});
  double lo = 0.0;
  cv::minMaxLoc(c.left(cv::Rect(0, 0, 38, 28)), &lo);
  EXPECT_EQ(lo, 255.0);
  cv::Scalar mean, flat, textured;
  cv::meanStdDev(c.left(cv::Rect(82, 62, 78, 58)), mean, flat);
  cv::meanStdDev(c.left(cv::Rect(0, 62, 78, 58)), mean, textured);
  EXPECT_LT(flat[0] * 4.0, textured[0]);
}

// Share of valid pixels within 1 px of the ground truth, and the density, of StereoBM on a
// stairs pair reduced to width x height.
void check_matchability(const std::string& name, int width, int height, double min_good,
                        double min_density) {
  Scene scene = preset(name);
  const Renderer renderer(scene);
  // 1.2 m before the first edge: the floor, the edge and the treads beyond it in view.
  const StereoPair pair = renderer.render(renderer.pose_at(0.0, scene.edges[0].z_m - 1.2), 7);
  cv::Mat left, right, truth, raw;
  const cv::Size size(width, height);
  cv::resize(pair.left, left, size, 0, 0, cv::INTER_AREA);
  cv::resize(pair.right, right, size, 0, 0, cv::INTER_AREA);
  cv::resize(pair.disparity, truth, size, 0, 0, cv::INTER_NEAREST);
  truth *= static_cast<double>(width) / pair.left.cols;

  constexpr int kDisparities = 80;
  constexpr int kBlock = 9;
  const int num_disparities = std::min(kDisparities, (width / 2) / 16 * 16);
  cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(num_disparities, kBlock);
  bm->compute(left, right, raw);
  int region = 0, valid = 0, good = 0;
  for (int v = kBlock / 2; v < height - kBlock / 2; ++v) {
    for (int u = num_disparities + kBlock / 2; u < width - kBlock / 2; ++u) {
      ++region;
      const double d = raw.at<short>(v, u) / 16.0;
      if (d <= 0.0) {
        continue;
      }
      ++valid;
      const double gt = truth.at<float>(v, u);
      if (gt > 0.0 && std::abs(d - gt) <= 1.0) {
        ++good;
      }
    }
  }
  const double good_share = valid > 0 ? static_cast<double>(good) / valid : 0.0;
  const double density = static_cast<double>(valid) / region;
  std::printf(
      "%s at %dx%d: StereoBM within 1 px of ground truth on %.1f%% of valid pixels, "
      "density %.1f%%\n",
      name.c_str(), width, height, 100.0 * good_share, 100.0 * density);
  EXPECT_GE(good_share, min_good);
  EXPECT_GE(density, min_density);
}

TEST(ScenegenMatch, StereoBMFindsTheGroundTruthOnStairs) {
  check_matchability("stairs-down", 320, 240, 0.85, 0.70);
}

TEST(ScenegenMatch, StereoBMFindsTheGroundTruthOnNoisyStairs) {
  check_matchability("noisy-stairs", 320, 240, 0.85, 0.70);
}

TEST(ScenegenMatch, StereoBMFindsTheGroundTruthAtTheSmallestResolution) {
  // 102x76 allows 48 disparities at most; the paper's smallest resolution.
  check_matchability("stairs-down", 102, 76, 0.70, 0.50);
}

TEST(ScenegenSequence, WritesTheEuRoCLayoutWithLabels) {
  const TempDir dir;
  Scene scene = preset("curb-12cm");
  set_resolution(scene, 160, 120);
  scene.output.max_frames = 12;
  scene.output.omit_right_frames = {3, 7};
  scene.output.right_offset_ns = 1500;
  scene.output.ground_truth = true;
  const SequenceSummary summary = write_sequence(scene, dir.path.string());
  EXPECT_EQ(summary.frames, 12);
  EXPECT_EQ(summary.right_frames, 10);
  EXPECT_EQ(summary.safe + summary.warning + summary.danger, 12);

  const fs::path cam0 = dir.path / "mav0" / "cam0";
  const fs::path cam1 = dir.path / "mav0" / "cam1";
  const std::vector<std::string> rows0 = read_lines(cam0 / "data.csv");
  const std::vector<std::string> rows1 = read_lines(cam1 / "data.csv");
  ASSERT_EQ(rows0.size(), 13u);
  ASSERT_EQ(rows1.size(), 11u);
  EXPECT_EQ(rows0[0], "#timestamp [ns],filename");
  EXPECT_EQ(rows1[0], "#timestamp [ns],filename");
  EXPECT_EQ(rows0[1], "1600000000000000000,1600000000000000000.png");
  EXPECT_EQ(rows0[4], "1600000000150000000,1600000000150000000.png");
  EXPECT_EQ(rows1[1], "1600000000000001500,1600000000000001500.png");
  EXPECT_EQ(rows1[4], "1600000000200001500,1600000000200001500.png");  // frame 3 omitted
  EXPECT_TRUE(fs::exists(cam0 / "data" / "1600000000150000000.png"));
  EXPECT_FALSE(fs::exists(cam1 / "data" / "1600000000150001500.png"));
  EXPECT_FALSE(fs::exists(cam1 / "data" / "1600000000350001500.png"));
  EXPECT_TRUE(fs::exists(cam1 / "data" / "1600000000400001500.png"));
  EXPECT_EQ(std::distance(fs::directory_iterator(cam1 / "data"), fs::directory_iterator{}), 10);
  const cv::Mat image =
      cv::imread((cam0 / "data" / "1600000000000000000.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(image.type(), CV_8UC1);
  EXPECT_EQ(image.size(), cv::Size(160, 120));

  const cv::Mat gt =
      cv::imread((dir.path / "ground_truth" / "disparity" / "1600000000000000000.png").string(),
                 cv::IMREAD_UNCHANGED);
  ASSERT_EQ(gt.type(), CV_16UC1);
  // Bottom row on the flat floor: a quarter of the 123.7 px at 640 columns.
  EXPECT_NEAR(gt.at<unsigned short>(119, 80) / 256.0, 123.7 / 4.0, 0.3);

  const std::vector<std::string> labels = read_lines(dir.path / "labels.csv");
  ASSERT_EQ(labels.size(), 13u);
  EXPECT_EQ(labels[0], "#timestamp [ns],frame,label,edge_distance_m");
  EXPECT_EQ(labels[1], "1600000000000000000,0,safe,4.5000");
  EXPECT_EQ(labels[12], "1600000000550000000,11,safe,3.9500");

  for (const fs::path& cam : {cam0, cam1}) {
    const std::vector<std::string> text = read_lines(cam / "sensor.yaml");
    ASSERT_FALSE(text.empty());
    EXPECT_NE(text[0].rfind("%YAML", 0), 0u);
    const YAML::Node sensor = YAML::LoadFile((cam / "sensor.yaml").string());
    for (const auto& [key, value] : {std::pair<std::string, std::string>{"sensor_type", "camera"},
                                     {"camera_model", "pinhole"},
                                     {"distortion_model", "radial-tangential"}}) {
      EXPECT_EQ(sensor[key].as<std::string>(), value);
    }
    EXPECT_EQ(sensor["resolution"].as<std::vector<int>>(), (std::vector<int>{160, 120}));
    EXPECT_EQ(sensor["intrinsics"].as<std::vector<double>>(),
              (std::vector<double>{250.0, 250.0, 79.5, 59.5}));
    EXPECT_EQ(sensor["distortion_coefficients"].as<std::vector<double>>(),
              std::vector<double>(4, 0.0));
    EXPECT_DOUBLE_EQ(sensor["rate_hz"].as<double>(), 20.0);
    const std::vector<double> t_bs = sensor["T_BS"]["data"].as<std::vector<double>>();
    ASSERT_EQ(t_bs.size(), 16u);
    EXPECT_DOUBLE_EQ(t_bs[3], cam == cam0 ? 0.0 : 0.12);
    EXPECT_DOUBLE_EQ(t_bs[0] + t_bs[5] + t_bs[10] + t_bs[15], 4.0);
  }

  // scene.yaml regenerates the same scene.
  const Scene again = load_scene_yaml((dir.path / "scene.yaml").string());
  EXPECT_EQ(scene_to_yaml(again), scene_to_yaml(scene));
  EXPECT_EQ(again.output.omit_right_frames, scene.output.omit_right_frames);
  EXPECT_DOUBLE_EQ(again.rig.focal_px, 250.0);
}

// The views as PGM (what the integration tests' walks use, for speed) are the same pixels
// as the PNG views, named so in data.csv and rgb.txt, and a replay reads them alike.
TEST(ScenegenSequence, PgmViewsReplayAsThePngViews) {
  const TempDir png_dir;
  const TempDir pgm_dir;
  Scene scene = preset("curb-12cm");
  set_resolution(scene, 160, 120);
  scene.output.max_frames = 4;
  scene.output.tum_rgbd = true;
  write_sequence(scene, png_dir.path.string());
  scene.output.pgm_views = true;
  write_sequence(scene, pgm_dir.path.string());

  const fs::path cam0 = pgm_dir.path / "mav0" / "cam0";
  EXPECT_EQ(read_lines(cam0 / "data.csv")[1], "1600000000000000000,1600000000000000000.pgm");
  EXPECT_EQ(read_lines(pgm_dir.path / "rgb.txt")[3],
            "1600000000.000000000 rgb/1600000000.000000000.pgm");
  EXPECT_FALSE(fs::exists(cam0 / "data" / "1600000000000000000.png"));

  const auto open = [](const TempDir& dir) {
    return ReplaySource(dir.path.string(), RecordingParams{}, ReplayOptions{false, false, 0},
                        [](std::string_view) {});
  };
  ReplaySource png = open(png_dir);
  ReplaySource pgm = open(pgm_dir);
  StereoFrame a, b;
  int frames = 0;
  while (png.read(a)) {
    ASSERT_TRUE(pgm.read(b)) << "frame " << frames;
    EXPECT_EQ(a.t_ns, b.t_ns);
    EXPECT_EQ(cv::norm(a.left, b.left, cv::NORM_INF), 0.0) << "frame " << frames;
    EXPECT_EQ(cv::norm(a.right, b.right, cv::NORM_INF), 0.0) << "frame " << frames;
    ++frames;
  }
  EXPECT_FALSE(pgm.read(b));
  EXPECT_EQ(frames, 4);
}

TEST(ScenegenSequence, UnwritableDirectoryIsAClearError) {
  const TempDir dir;
  std::ofstream(dir.path / "file") << "x";
  Scene scene = preset("flat-floor");
  scene.output.max_frames = 1;
  EXPECT_THROW(write_sequence(scene, (dir.path / "file" / "out").string()), OutputError);
}

TEST(ScenegenYaml, ReadsPresetsOverridesAndReportsWhereItIsWrong) {
  const Scene scene = parse_scene_yaml(
      "preset: curb-12cm\n"
      "rig: {width: 320, height: 240, focal_px: 500}\n"
      "edges:\n"
      "  - {type: stairs, z_m: 3, riser_m: 0.15, tread_m: 0.3, steps: 4, yaw_deg: 10}\n"
      "render:\n"
      "  low_texture: [{space: world, x: [-1, 0], z: [2, 3], factor: 0.1}]\n");
  EXPECT_EQ(scene.name, "curb-12cm");
  EXPECT_EQ(scene.rig.width, 320);
  ASSERT_EQ(scene.edges.size(), 1u);
  EXPECT_TRUE(scene.edges[0].kind == EdgeKind::kStairs && scene.edges[0].steps == 4);
  EXPECT_DOUBLE_EQ(scene.edges[0].yaw_deg, 10.0);
  ASSERT_EQ(scene.render.low_texture.size(), 1u);
  EXPECT_DOUBLE_EQ(scene.render.low_texture[0].y1, 3.0);
  EXPECT_EQ(*scene.walk.stop_at_z_m, 4.0);  // from the preset

  auto message = [](const std::string& text) {
    try {
      parse_scene_yaml(text, "bad.yaml");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("rig:\n  widht: 3\n"), "bad.yaml:2:3: unknown key 'widht' in rig");
  EXPECT_EQ(message("rig:\n  width: wide\n"), "bad.yaml:2:10: rig.width: expected an integer");
  EXPECT_EQ(message("walk: {duration_s: -1}\n"),
            "bad.yaml: walk.duration_s must be within 0..36000");
  EXPECT_NE(message("edges: [{type: ramp}]\n").find("expected curb, stairs or profile"),
            std::string::npos);
  EXPECT_NE(message("rig: [1, 2\n").find("bad.yaml:"), std::string::npos);
  EXPECT_THROW(load_scene_yaml("/nonexistent/scene.yaml"), SceneError);
}

}  // namespace
}  // namespace stepguard::scenegen
