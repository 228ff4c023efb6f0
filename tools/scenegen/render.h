#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "tools/scenegen/scene.h"
#include "tools/scenegen/terrain.h"
#include "tools/scenegen/texture.h"

namespace stepguard::scenegen {

// Where the left camera's optical centre is, in the world frame, and how the rig is turned:
// the optical axis looks along +z pitched down by tilt_deg, then the rig is rolled by
// roll_deg about that axis (positive: the floor's down direction leans to image +x, the
// pipeline's Mount convention). The right camera sits baseline_m along the rolled image x.
struct CameraPose {
  Vec3 position;
  double tilt_deg = 38.0;
  double roll_deg = 0.0;
};

// One rendered rectified pair: 8-bit grey left and right images and the left image's
// ground-truth disparity (CV_32F, f * B / Z at the pixel centre, 0 where no surface).
struct StereoPair {
  cv::Mat left;
  cv::Mat right;
  cv::Mat disparity;
};

// Renders a scene's terrain through its rig by ray casting. Building one generates the
// texture tile (some tens of milliseconds); rendering is const and may run concurrently.
class Renderer {
 public:
  explicit Renderer(const Scene& scene);

  // The pose of a rig whose camera's foot point is (x_m, z_m): camera_height_m above the
  // floor there, so the rig drops with the floor when the walker crosses a curb, at the
  // rig's tilt and no roll.
  CameraPose pose_at(double x_m, double z_m) const;

  // Renders both images. frame selects the pixel-noise stream (with the scene's seed), so
  // a sequence is the same on every run.
  StereoPair render(const CameraPose& pose, std::uint64_t frame = 0) const;

  // The ray through pixel (u, v) (pixel centres at integers) of the left or right camera.
  Hit cast_pixel(const CameraPose& pose, double u, double v, bool right_camera = false) const;

  const Terrain& terrain() const { return terrain_; }
  const Scene& scene() const { return scene_; }

  // The camera's axes in the world for a pose: image x, image y (down) and optical axis
  // (the columns of the camera-to-world rotation; the IMU model differentiates them).
  struct Axes {
    Vec3 x, y, z;
  };
  static Axes axes_of(const CameraPose& pose);

 private:
  Vec3 ray_dir(const Axes& axes, double u, double v) const;
  // The terrain's hit, or a box's where one is nearer.
  Hit cast_scene(const Terrain::Origin& origin, const Vec3& dir) const;
  double radiance(const Hit& hit, double u_frac, double v_frac) const;
  void render_rows(const CameraPose& pose, int row_begin, int row_end, cv::Mat& left,
                   cv::Mat& right, cv::Mat& disparity) const;
  cv::Mat finish(const cv::Mat& radiance, std::uint64_t noise_seed) const;

  Scene scene_;
  Terrain terrain_;
  std::vector<double> box_base_y_;  // per box: the floor height under its centre
  std::shared_ptr<const Texture> texture_;
};

// Convenience for a single pair: builds a Renderer and renders the pose.
StereoPair render_pair(const Scene& scene, const CameraPose& pose, std::uint64_t frame = 0);

}  // namespace stepguard::scenegen
