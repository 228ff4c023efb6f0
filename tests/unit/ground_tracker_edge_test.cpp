// Issue 23, "The floor never becomes the level below": at the top of a flight of steps the
// ground tracker must never take the level beyond the edge for the user's floor, however
// close to the camera's height a plane through it passes. First the exact plane through
// the lower level that the 3 cm height check lets pass, handed to the tracker as a fit; then
// the real stages (matcher, ground fit and tracker, drop-off classifier, arbiter) on rendered
// frames of a walker who approaches a flight down slowly and stands at its top while the
// rig's tilt keeps changing, with the rig's gyroscope on the frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "alerts/arbiter.h"
#include "config/config.h"
#include "daemon/service.h"
#include "pipeline/geometry/ground_geometry.h"
#include "pipeline/ground/ground_plane_fitter.h"
#include "pipeline/ground/ground_tracker.h"
#include "pipeline/ground/gyro_integrator.h"
#include "pipeline/hazards/dropoff_classifier.h"
#include "pipeline/runtime/stereo_stages.h"
#include "rig_calibration.h"
#include "synthetic_disparity.h"
#include "tools/scenegen/render.h"

namespace stepguard::ground_tracker_edge_test {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kDegree = std::numbers::pi / 180.0;
constexpr double kFrameS = 0.05;  // 20 frames per second
constexpr double kRiserM = 0.17;

std::int64_t ns(double t) {
  return static_cast<std::int64_t>(std::llround(t * 1e9));
}

// The walking presets' motion on the seed mount (0.78 m, 38 deg): tilt +-5 deg at 1.8 Hz,
// roll +-2 deg at the stride's 0.9 Hz, a 2 deg bump every 1.7 s. It goes on while the walker
// stands at the top: the rig's tilt keeps changing there.
Mount rig_at(double t, double tilt_deg = 38.0) {
  Mount m;
  m.tilt_deg = tilt_deg + 5.0 * std::sin(2.0 * kTwoPi * 0.9 * t);
  const double since_bump = std::fmod(t, 1.7);
  if (since_bump < 0.2) {
    m.tilt_deg += 2.0 * std::sin(std::numbers::pi * since_bump / 0.2);
  }
  m.roll_deg = 2.0 * std::sin(kTwoPi * 0.9 * t + 0.4);
  return m;
}

// The camera's angular rate that turns the rig as rig_at() does (no yaw): inverting
// tilt' = -w_x cos(roll) and roll' = w_z - w_x sin(roll) tan(tilt), as
// ground_tracker_gyro_test.cpp does.
cv::Vec3d rig_rate_rad_s(double t) {
  constexpr double h = 1e-5;
  const Mount before = rig_at(t - h), after = rig_at(t + h), now = rig_at(t);
  const double tilt_rate = (after.tilt_deg - before.tilt_deg) / (2.0 * h) * kDegree;
  const double roll_rate = (after.roll_deg - before.roll_deg) / (2.0 * h) * kDegree;
  const double roll = now.roll_deg * kDegree, tilt = now.tilt_deg * kDegree;
  const double w_x = -tilt_rate / std::cos(roll);
  return {w_x, 0.0, roll_rate + w_x * std::sin(roll) * std::tan(tilt)};
}

// The plane that descends forward by alpha through the lower level (drop_m below the user's
// floor) at forward distance through_m, seen from a camera height_m above the user's floor:
// its height at the camera is (height + drop - through tan alpha) cos alpha. Solved for the
// alpha that makes it camera_height_m (bisection: it falls as alpha grows).
double tilt_through_lower_level(double height_m, double drop_m, double through_m,
                                double camera_height_m) {
  double lo = 0.0, hi = 30.0 * kDegree;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double at_camera = (height_m + drop_m - through_m * std::tan(mid)) * std::cos(mid);
    (at_camera > camera_height_m ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi) / kDegree;
}

// The views from the top of a flight (danger): the user's floor ends 0.7 m ahead, the first
// tread 17 cm below it beyond. The fit's region, the floor nearer than 1.2 m, holds the
// user's floor from 0.62 m to the edge in its nearest rows, and the tread beyond. From
// 0.65 m, the user's floor has nearly left the view: the nearest rows see the tread.
constexpr double kEdgeM = 0.7, kNearerEdgeM = 0.65;
// The plane through the tread 1.0 m ahead whose height at the camera is 2.5 cm off the
// mount's, inside the fitter's 3 cm: with the rig at 38 deg it is tilted 7.8 deg less,
// like the issue's walk (19 deg instead of 27).
constexpr double kThroughM = 1.0, kCandidateHeightM = 0.805;

// A matcher's noise, 0.2 px, on an exact disparity image (CV_16S, 1/16 px).
void add_matching_noise(cv::Mat& disparity16, std::uint64_t seed) {
  cv::RNG random(seed + 1);
  for (int v = 0; v < disparity16.rows; ++v) {
    auto* row = disparity16.ptr<short>(v);
    for (int u = 0; u < disparity16.cols; ++u) {
      if (row[u] > 0) {
        row[u] = cv::saturate_cast<short>(row[u] + random.gaussian(3.2));
      }
    }
  }
}

// Where the fit comes from at the top of the flight, and what the tracker had before it.
enum class Before { kGyroscope, kGaitModel, kNothing };

struct AtTheTop {
  int candidates = 0;            // frames whose fit is the plane through the lower level
  int found = 0;                 // ... which the fitter takes for a floor (support at the pose)
  int accepted = 0;              // ... which the tracker fuses
  std::array<int, 5> refused{};  // frames at the top, by GroundRejection
  std::array<int, 5> refused_candidates{};  // ... of those the fitter took for a floor
  double worst_tilt_error_deg = 0.0;        // of the estimate against the rig, while not lost
  double worst_height_error_m = 0.0;
  int lost = 0;                                        // frames lost
  int safe = 0, warning = 0, danger = 0, unknown = 0;  // drop-off states against the estimate
  GroundFit candidate;                  // the first candidate the fitter took for a floor
  double candidate_tilt_off_deg = 0.0;  // how much less tilted than the rig it is
  double floor_rms_m = 0.0;             // the mean RMS residual of the walk's floor fits
};

// 8 s of walking on a flat floor (each frame's fit the fitter's own, on the floor's exact
// disparity with the matcher's noise), then at the top of the flight: 0.25 s of the fitter's
// own fits of the view there, then 1.5 s in which every frame's fit is the plane through the
// lower level, judged by the fitter on that frame's points. The tracker has the gyroscope's
// rates (kGyroscope), or the gait model alone (kGaitModel); or it starts at the top with
// nothing (kNothing). The residual test (ground.max_residual_ratio) is left out: the
// synthetic floor's fits leave 3 mm, against which the plane's 11 mm reads as a straddle,
// but on the issue's walk, with a real camera's floor, that test let it pass; the tests
// under test here do not depend on it.
AtTheTop stand_at_the_top(const GroundTrackerParams& params, Before before,
                          double edge_m = kEdgeM) {
  const RectifiedGeometry g = testing::seed_geometry();
  const Mount configured;
  GroundTrackerParams p = params;
  p.use_gyro = before == Before::kGyroscope;
  p.max_residual_ratio = 0.0;
  GroundTracker tracker(p, GaitParams{}, configured);
  GroundPlaneFitter fitter(GroundFitParams{}, g, configured);
  DropOffClassifier classifier(DropOffParams{}, g, configured);
  GyroIntegrator gyro;
  const cv::Rect view(cv::Point(0, 0), g.size);
  const int min_d16 = 16;
  const double top_s = before == Before::kNothing ? 0.0 : 8.0;
  std::int64_t next_sample_ns = 0;
  AtTheTop out;
  double floor_rms_sum = 0.0;
  int floor_fits = 0;
  for (int frame = 0; frame * kFrameS < top_s + 1.75; ++frame) {
    const double t = frame * kFrameS;
    for (; next_sample_ns <= ns(t); next_sample_ns += 5'000'000) {
      gyro.add({next_sample_ns, rig_rate_rad_s(static_cast<double>(next_sample_ns) * 1e-9), {}});
    }
    const GyroInterval interval = gyro.take();
    const Mount rig = rig_at(t);
    const bool at_top = t >= top_s;
    cv::Mat disparity =
        testing::floor_disparity(g, rig, at_top ? edge_m : -1.0, at_top ? kRiserM : 0.0);
    add_matching_noise(disparity, static_cast<std::uint64_t>(frame));
    GroundFit fit = fitter.fit(disparity, view, min_d16, tracker.predict(ns(t), interval));
    const bool candidate = at_top && t >= top_s + 0.25;
    if (candidate) {
      Mount plane_mount = rig;
      const double alpha =
          tilt_through_lower_level(rig.camera_height_m, kRiserM, kThroughM, kCandidateHeightM);
      plane_mount.tilt_deg -= alpha;
      if (out.found == 0) {
        out.candidate_tilt_off_deg = alpha;
      }
      plane_mount.camera_height_m = kCandidateHeightM;
      const std::vector<DisparityPoint> points(fitter.points().begin(), fitter.points().end());
      fit = fitter.judge_plane(floor_disparity_plane(plane_mount, g), points);
      ++out.candidates;
      if (fit.found && out.found++ == 0) {
        out.candidate = fit;
      }
    }
    const GroundEstimate& e = tracker.update(ns(t), fit, interval);
    if (!at_top) {
      if (fit.found) {
        floor_rms_sum += fit.rms_residual_m, ++floor_fits;
      }
      continue;
    }
    out.accepted += candidate && fit.found && e.state == GroundState::kTracked;
    if (candidate && fit.found) {
      ++out.refused_candidates[static_cast<std::size_t>(e.rejection)];
    }
    ++out.refused[static_cast<std::size_t>(e.rejection)];
    if (e.state == GroundState::kLost) {
      ++out.lost;
    } else {
      out.worst_tilt_error_deg =
          std::max(out.worst_tilt_error_deg, std::abs(e.mount.tilt_deg - rig.tilt_deg));
      out.worst_height_error_m = std::max(out.worst_height_error_m,
                                          std::abs(e.mount.camera_height_m - rig.camera_height_m));
    }
    classifier.set_mount(e.mount);
    const DropOffState state = classifier.classify(disparity, view, min_d16).state;
    out.safe += state == DropOffState::kSafe;
    out.warning += state == DropOffState::kWarning;
    out.danger += state == DropOffState::kDanger;
    out.unknown += state == DropOffState::kUnknown;
  }
  out.floor_rms_m = floor_fits ? floor_rms_sum / floor_fits : 0.0;
  return out;
}

// The tracker as it was before issue 23: the height check and the filter's gate alone.
GroundTrackerParams before_issue_23() {
  GroundTrackerParams p;
  p.attitude_tolerance_deg = 0.0;
  p.near_floor_tolerance_m = 0.0;
  return p;
}

const char* name_of(Before before) {
  switch (before) {
    case Before::kGyroscope:
      return "gyroscope";
    case Before::kGaitModel:
      return "gait model";
    case Before::kNothing:
      return "nothing";
  }
  return "?";
}

void print(const char* what, Before before, const AtTheTop& r) {
  const auto refused = [&](GroundRejection why) {
    return r.refused[static_cast<std::size_t>(why)];
  };
  std::printf(
      "  %-6s after %-10s: %2d of %2d fits through the lower level accepted (refused: near "
      "floor %2d, attitude %2d, straddle %2d, jump %2d); tilt off by up to %5.2f deg, height "
      "%4.1f mm; lost %2d frames; drop-off safe %2d, warning %2d, danger %2d, unknown %2d\n",
      what, name_of(before), r.accepted, r.found, refused(GroundRejection::kNearFloor),
      refused(GroundRejection::kAttitude), refused(GroundRejection::kStraddle),
      refused(GroundRejection::kJump), r.worst_tilt_error_deg, 1000.0 * r.worst_height_error_m,
      r.lost, r.safe, r.warning, r.danger, r.unknown);
}

TEST(GroundTrackerEdge, ThePlaneThroughTheLevelBelowIsRefusedThoughItsHeightPasses) {
  for (const double edge_m : {kEdgeM, kNearerEdgeM}) {
    SCOPED_TRACE(::testing::Message() << "the edge " << edge_m << " m ahead");
    // The plane itself: a floor to the fitter (support, height within 3 cm, tilt within its
    // limits) through the tread. From 0.7 m the user's floor at their feet is 11 cm above
    // it; from 0.65 m the nearest rows see the tread, which the plane crosses 8 deg off.
    const AtTheTop plane = stand_at_the_top(GroundTrackerParams{}, Before::kNothing, edge_m);
    const GroundFit& c = plane.candidate;
    std::printf(
        "edge %.2f m ahead: the plane through the tread 1.0 m ahead: height %.3f m (mount "
        "0.78), tilt %.2f deg less than the rig's, %.0f %% support, residual %.1f mm; the floor "
        "in the nearest rows %.1f cm above it (%d points), tilted %.2f deg more than it (+-%.2f)\n",
        edge_m, c.mount.camera_height_m, plane.candidate_tilt_off_deg, 100.0 * c.inlier_share,
        1000.0 * c.rms_residual_m, 100.0 * c.near_offset_m, c.near_points,
        c.near_floor.tilt_deg - c.mount.tilt_deg, c.near_tilt_sigma_deg);
    ASSERT_TRUE(c.found) << to_string(c.refusal);
    EXPECT_LT(std::abs(c.mount.camera_height_m - Mount{}.camera_height_m),
              GroundFitParams{}.max_height_change_m);
    ASSERT_TRUE(c.near_floor_seen);
    if (edge_m == kEdgeM) {
      EXPECT_GT(c.near_offset_m, 0.08);
    } else {
      EXPECT_LT(std::abs(c.near_offset_m), 0.03) << "the median alone would let it pass";
      EXPECT_GT(c.near_floor.tilt_deg - c.mount.tilt_deg, 6.0);
    }

    for (const Before before : {Before::kGyroscope, Before::kGaitModel, Before::kNothing}) {
      SCOPED_TRACE(name_of(before));
      const AtTheTop old = stand_at_the_top(before_issue_23(), before, edge_m);
      const AtTheTop now = stand_at_the_top(GroundTrackerParams{}, before, edge_m);
      print("before", before, old);
      print("now", before, now);
      if (before == Before::kGyroscope) {
        std::printf("  (the floor's fits on the way: residual %.1f mm)\n",
                    1000.0 * now.floor_rms_m);
      }
      ASSERT_GE(now.found, 10) << "the plane is no floor to the fitter";
      // What the issue measured: the plane is taken, the level below becomes the floor, and
      // the flight ahead reads safe.
      EXPECT_GT(old.accepted, old.found / 2);
      EXPECT_GT(old.safe, 0);
      // Now: never taken, whatever the tracker had before. The estimate is the prediction
      // (the gyroscope's or the gait model's tilt, the height held) until the ground is
      // lost, then the mount; the flight is a danger throughout.
      EXPECT_EQ(now.accepted, 0);
      EXPECT_EQ(now.refused_candidates[static_cast<std::size_t>(GroundRejection::kNearFloor)],
                now.found);
      EXPECT_EQ(now.safe, 0);
      EXPECT_EQ(now.warning, 0);
      if (before == Before::kGyroscope) {
        EXPECT_LT(now.worst_tilt_error_deg, 1.0);
      } else if (before == Before::kGaitModel) {
        EXPECT_LT(now.worst_tilt_error_deg, 2.5);
      }
      if (before != Before::kNothing) {
        EXPECT_LT(now.worst_height_error_m, 0.01);
        EXPECT_GT(now.lost, 0) << "held for ever: the ground must be lost in the end";
      }
    }
  }
}

TEST(GroundTrackerEdge, ItsTiltAloneRefusesItAgainstTheGyroscopeAndTheGaitModel) {
  // The near-floor test off, and the prediction kept through the whole stand: the plane's
  // 8 deg from the predicted tilt refuse it, against the gyroscope's prediction as against
  // the gait model's. (Lost, the mount is a guess and there is no prediction to hold a fit
  // to: the near floor is the test that refuses it then.)
  GroundTrackerParams params;
  params.near_floor_tolerance_m = 0.0;
  params.lost_after_s = 5.0;
  for (const Before before : {Before::kGyroscope, Before::kGaitModel}) {
    SCOPED_TRACE(name_of(before));
    const AtTheTop now = stand_at_the_top(params, before);
    print("tilt", before, now);
    EXPECT_EQ(now.lost, 0);
    EXPECT_EQ(now.accepted, 0);
    EXPECT_EQ(now.refused_candidates[static_cast<std::size_t>(GroundRejection::kAttitude)],
              now.found);
    EXPECT_EQ(now.safe, 0);
  }
}

// The rendered walk: along +z at speed_mps towards a flight down whose first riser is at
// edge_z_m, stopping stop_before_m before it for stand_s; the rig moves as rig_at() all the
// while (also standing: the rig's tilt keeps changing at the top).
struct EdgeWalk {
  double edge_z_m = 3.0;
  double stop_before_m = 0.8;
  double speed_mps = 0.5;
  double stand_s = 3.0;
  bool gyro = true;

  double stop_s() const { return (edge_z_m - stop_before_m) / speed_mps; }
  double foot_z(double t) const { return std::min(speed_mps * t, edge_z_m - stop_before_m); }
};

struct WalkFrame {
  double t = 0.0;
  double edge_m = 0.0;  // from the camera's foot point
  Mount truth;
  HazardReport report;
  Cue cue = Cue::kNone;
};

std::vector<WalkFrame> walk_to_the_top(const EdgeWalk& walk) {
  scenegen::Scene scene;
  scene.edges = {scenegen::stairs(walk.edge_z_m, kRiserM, 0.28, 6)};
  scene.render.noise_sigma = 1.0;
  scenegen::set_resolution(scene, 320, 240);
  Config config;
  config.rectifier = {320, 240};
  config.ground.use_gyro = walk.gyro;
  const scenegen::Renderer renderer(scene);
  StereoStages stages(pipeline_params(config, testing::rig_calibration(scene.rig)));
  Arbiter arbiter(config.arbiter);
  GyroIntegrator gyro;
  std::int64_t next_sample_ns = 0;
  StereoFrame in;
  DisparityFrame disparity;
  std::vector<WalkFrame> frames;
  for (int i = 0; i * kFrameS < walk.stop_s() + walk.stand_s; ++i) {
    WalkFrame f;
    f.t = i * kFrameS;
    for (; next_sample_ns <= ns(f.t); next_sample_ns += 5'000'000) {
      gyro.add({next_sample_ns, rig_rate_rad_s(static_cast<double>(next_sample_ns) * 1e-9), {}});
    }
    f.truth = rig_at(f.t, scene.rig.tilt_deg);
    f.edge_m = walk.edge_z_m - walk.foot_z(f.t);
    scenegen::CameraPose pose = renderer.pose_at(0.0, walk.foot_z(f.t));
    pose.tilt_deg = f.truth.tilt_deg;
    pose.roll_deg = f.truth.roll_deg;
    const scenegen::StereoPair pair = renderer.render(pose, static_cast<std::uint64_t>(i));
    in.left = pair.left;
    in.right = pair.right;
    in.index = static_cast<std::uint64_t>(i);
    in.t_ns = in.t_mono_ns = ns(f.t);
    in.gyro = walk.gyro ? gyro.take() : GyroInterval{};
    stages.match(in, disparity);
    stages.perceive(disparity, f.report);
    arbiter.update(f.report, in.t_mono_ns);
    f.cue = arbiter.cue();
    frames.push_back(f);
  }
  return frames;
}

TEST(GroundTrackerEdge, StandingAtTheTopOfAFlightTheFloorStaysTheUpperOne) {
  // 0.8 m before the first riser (danger), looking 38 +-5 deg down: the user's floor fills
  // the nearest rows of the fit's region, the treads the rest.
  for (const bool with_gyro : {true, false}) {
    SCOPED_TRACE(with_gyro ? "gyroscope" : "gait model");
    EdgeWalk walk;
    walk.gyro = with_gyro;
    const std::vector<WalkFrame> frames = walk_to_the_top(walk);
    int standing = 0, tracked = 0, lost = 0, danger_cue = 0, safe = 0, not_danger = 0;
    int refused[5] = {0, 0, 0, 0, 0};
    double tilt_max = 0.0, height_max = 0.0;
    for (const WalkFrame& f : frames) {
      const GroundEstimate& g = f.report.ground;
      ++refused[static_cast<int>(g.rejection)];
      if (f.edge_m < 1.0) {
        // Within the danger distance: never safe, whatever the floor did.
        safe += f.report.dropoff.state == DropOffState::kSafe;
      }
      if (f.t < walk.stop_s()) {
        continue;
      }
      ++standing;
      tracked += g.state == GroundState::kTracked;
      lost += g.state == GroundState::kLost;
      danger_cue += f.cue == Cue::kDanger;
      not_danger += f.report.dropoff.state != DropOffState::kDanger;
      if (g.state != GroundState::kLost) {
        tilt_max = std::max(tilt_max, std::abs(g.mount.tilt_deg - f.truth.tilt_deg));
        height_max =
            std::max(height_max, std::abs(g.mount.camera_height_m - f.truth.camera_height_m));
      }
    }
    std::printf(
        "%s: standing 0.8 m before the flight for %d frames: floor tracked on %d, lost on %d; "
        "tilt off by up to %.2f deg, height %.1f mm; frames not danger %d, cue danger on %d; "
        "safe within 1 m %d; fits refused over the walk: straddle %d, near floor %d, attitude "
        "%d, jump %d\n",
        with_gyro ? "gyroscope " : "gait model", standing, tracked, lost, tilt_max,
        1000.0 * height_max, not_danger, danger_cue, safe, refused[1], refused[2], refused[3],
        refused[4]);
    EXPECT_GT(tracked, standing / 3) << "the upper floor left the view: nothing is tested";
    EXPECT_EQ(lost, 0);
    EXPECT_LT(tilt_max, 1.5);
    EXPECT_LT(height_max, 0.02);
    EXPECT_EQ(safe, 0);
    EXPECT_EQ(not_danger, 0);
    EXPECT_EQ(danger_cue, standing);
    // A real walk's fits pass the new tests: none refused for its attitude or its near floor.
    EXPECT_EQ(refused[static_cast<int>(GroundRejection::kAttitude)], 0);
    EXPECT_EQ(refused[static_cast<int>(GroundRejection::kNearFloor)], 0);
  }
}

}  // namespace
}  // namespace stepguard::ground_tracker_edge_test
