#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tools/scenegen/impairments.h"

namespace stepguard::scenegen {

// A scene that cannot be rendered: a bad value in a scene file or a parameter struct.
// The message names the field (and, from a file, path:line:column).
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The ideal rectified stereo rig: no distortion, the same K for both cameras, principal
// point at the image centre ((w-1)/2, (h-1)/2), the right camera +baseline_m along the
// left camera's x axis. The defaults are the seed paper's mount (section 4): at 0.78 m
// and 38 degrees below the horizontal, 480 rows at f = 1000 px see the floor from about
// 0.62 m to 1.69 m ahead.
struct Rig {
  int width = 640;
  int height = 480;
  double focal_px = 1000.0;
  double baseline_m = 0.12;
  double camera_height_m = 0.78;  // optical centre above the floor at the camera's foot point
  double tilt_deg = 38.0;         // optical axis below the horizontal
  double rate_hz = 20.0;

  double cx() const { return (width - 1) * 0.5; }
  double cy() const { return (height - 1) * 0.5; }
};

// One step of a height profile: beyond s_m along the edge normal the floor changes by
// dh_m (negative: a drop, positive: a rise). The floor at exactly s_m is the near side's.
struct ProfileStep {
  double s_m = 0.0;
  double dh_m = 0.0;
};

// The kinds of edge a terrain is built of.
enum class EdgeKind { kCurb, kStairs, kProfile };

// A straight edge across the walking direction with a piecewise-constant height profile
// along its normal. The profile's s = 0 line crosses x = 0 at z_m; the line is rotated by
// yaw_deg about the vertical (positive: the edge comes closer on the right, +x). Edges
// add up: each lowers (or raises) the floor beyond its lines.
struct Edge {
  EdgeKind kind = EdgeKind::kCurb;
  double z_m = 0.0;
  double yaw_deg = 0.0;
  double drop_m = 0.12;              // kCurb: how far the floor drops at the edge
  double riser_m = 0.17;             // kStairs: height of each step
  double tread_m = 0.28;             // kStairs: depth of each tread between two risers
  int steps = 8;                     // kStairs: number of risers, the last one onto the lower floor
  bool up = false;                   // kStairs: the flight rises (each riser lifts the floor)
  std::vector<ProfileStep> profile;  // kProfile: the steps themselves
};

// A descending curb or single step of drop_m at z_m.
Edge curb(double z_m, double drop_m, double yaw_deg = 0.0);
// A descending staircase whose first riser is at z_m.
Edge stairs(double z_m, double riser_m, double tread_m, int steps, double yaw_deg = 0.0);
// An ascending staircase whose first riser is at z_m: the floor rises by riser_m at each.
Edge stairs_up(double z_m, double riser_m, double tread_m, int steps, double yaw_deg = 0.0);

// An axis-aligned box standing on the floor (an obstacle, a pole when thin, a wall when
// wide and tall): x0..x1 across and z0..z1 along the walk, in metres, its base on the floor
// under its centre and its top height_m above that.
struct Box {
  double x0 = 0.0;
  double x1 = 0.0;
  double z0 = 0.0;
  double z1 = 0.0;
  double height_m = 0.5;
};
// The profile steps of an edge (curbs and stairs expanded), sorted by s.
std::vector<ProfileStep> edge_profile(const Edge& edge);

// Where a region lives: on the world's surfaces or on the image.
enum class RegionSpace { kWorld, kImage };

// An axis-aligned rectangle. In kWorld: x0..x1 is world x and y0..y1 world z, in metres
// (it covers treads and risers alike). In kImage: column and row as fractions 0..1 of the
// image width and height, so it survives a change of resolution.
struct Region {
  RegionSpace space = RegionSpace::kWorld;
  double x0 = 0.0;
  double x1 = 0.0;
  double y0 = 0.0;
  double y1 = 0.0;
  double factor = 0.2;  // texture contrast inside a low-texture region (unused for exposure)
};

// How the images are made beyond the geometry.
struct RenderOptions {
  int supersample = 2;              // rays per pixel along each axis (2: 2x2 rays)
  double noise_sigma = 0.0;         // Gaussian pixel noise, grey levels
  double blur_sigma_px = 0.0;       // Gaussian optical blur, pixels (0: none)
  double texture_contrast = 1.0;    // global texture contrast
  std::vector<Region> low_texture;  // texture contrast multiplied by the region's factor
  std::vector<Region> overexposed;  // saturated to 255 in both images
};

// The walker's path: along +z from start_z_m at speed_mps, optionally standing still for
// stand_s seconds once the camera's foot point reaches stop_at_z_m.
struct Walk {
  double start_z_m = 0.0;
  double x_m = 0.0;  // lateral position of the camera's foot point
  double speed_mps = 1.0;
  double duration_s = 10.0;
  std::optional<double> stop_at_z_m;
  double stand_s = 0.0;
};

// One sample of a recorded rig motion: tilt and roll offsets at a time.
struct MotionSample {
  double t_s = 0.0;
  double tilt_deg = 0.0;
  double roll_deg = 0.0;
};

// How walking moves the rig while the walker moves (robotic-sensing-partially-sighted.txt,
// section 2: each rotation a sinusoid, eq. 1, with f_pitch = 2 f_roll): tilt and height
// oscillate at twice the stride frequency, roll at it; bumps add a short pitch jolt (a
// rollator's wheel over a paving joint). All zero: the rig is carried without motion.
struct Motion {
  double stride_hz = 0.9;            // roll frequency; pitch and height run at twice it
  double pitch_amplitude_deg = 0.0;  // tilt swings this far either side of the rig's
  double roll_amplitude_deg = 0.0;
  double bob_amplitude_m = 0.0;  // height swings this far either side
  double bump_every_s = 0.0;     // a bump this often (0: none)
  double bump_pitch_deg = 0.0;   // peak of a bump's jolt
  double bump_s = 0.2;           // length of a bump
  // A recorded motion (t_s,tilt_deg,roll_deg rows, e.g. from an IMU) replayed, looping,
  // instead of the sinusoids of tilt and roll; empty: none.
  std::string trace_csv;
  std::vector<MotionSample> trace;  // trace_csv's rows, loaded with the scene
};

// The rig's IMU, written as EuRoC's mav0/imu0 (data.csv and sensor.yaml): its gyroscope
// measures how the motion turns the camera, with a constant bias and white noise; its
// accelerometer the specific force (gravity and the bob's acceleration). It sits as a
// body frame does, x forward, y left, z up: the camera's axes are "-y,-z,x" of it
// (imu.camera_axes).
struct ImuModel {
  double rate_hz = 0.0;                        // 0: no IMU written
  double gyro_bias_dps[3] = {0.8, -0.6, 0.4};  // per IMU axis, as an uncalibrated MEMS part
  double gyro_noise_dps = 0.3;                 // per sample
  double accel_noise_m_s2 = 0.05;              // per sample
};

// The paper's distance bands, on the horizontal floor distance from the camera's foot
// point to the nearest descending edge ahead.
struct LabelBands {
  double danger_m = 1.00;      // danger when 0 <= d < danger_m (also out of view, too close)
  double warning_m = 1.69;     // warning when danger_m <= d < warning_m, safe beyond
  double half_width_m = 0.30;  // lateral reach of the rollator: an angled edge's nearest point
};

// What write_sequence puts on disk besides the images.
struct OutputOptions {
  std::int64_t right_offset_ns = 0;    // added to cam1's timestamps (pairing tests)
  std::vector<int> omit_right_frames;  // frame indices written without a right image
  bool ground_truth = false;           // ground_truth/disparity/<t_ns>.png
  bool tum_rgbd = false;               // also the TUM RGB-D layout: depth camera frames
  bool pgm_views = false;              // the views as binary PGM, not PNG (tests: no decoding)
  int max_frames = 0;                  // stop after this many frames (0: the whole walk)
};

// Everything that defines a synthetic sequence, so that it can be regenerated.
struct Scene {
  std::string name = "custom";
  std::string description;
  std::uint64_t seed = 1;
  Rig rig;
  std::vector<Edge> edges;
  std::vector<Box> boxes;
  Walk walk;
  Motion motion;
  ImuModel imu;
  RenderOptions render;
  Impairments impairments;  // how the rig departs from the ideal one (none by default)
  LabelBands bands;
  OutputOptions output;
};

// Changes the resolution and scales the focal length with the height, so that the
// vertical field of view, and with it the floor range the bands rely on, stays the same.
void set_resolution(Scene& scene, int width, int height);

// Throws SceneError naming the first field that cannot be rendered.
void validate(const Scene& scene);

}  // namespace stepguard::scenegen
