#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "tools/scenegen/photo_texture.h"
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

// Where the rig is dt_s after the frame's first row starts its exposure: what motion blur
// and a rolling shutter sample (scene.impairments.exposure_s, readout_s).
using PoseAtOffset = std::function<CameraPose(double dt_s)>;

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
  // The same with the rig moving during the frame: each row's rays are cast from where the
  // rig is while that row is exposed. pose_at must be safe to call from several threads.
  StereoPair render(const PoseAtOffset& pose_at, std::uint64_t frame) const;

  // The ray through pixel (u, v) (pixel centres at integers) of the left or right camera.
  // Impaired cameras (scene.impairments) cast their own, impaired, rays.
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
  // A camera's rays: the rig's intrinsics with the view's impairment.
  struct ViewRays {
    double focal_px = 1.0;
    double cx = 0.0;
    double cy = 0.0;
    double cos_roll = 1.0;
    double sin_roll = 0.0;
    double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0;
    bool distorted = false;
  };
  static ViewRays view_rays(const Rig& rig, const ViewImpairment& view);
  static Vec3 ray_dir(const Axes& axes, const ViewRays& view, double u, double v);
  // When row v is exposed, a fraction 0..1 into its exposure, in seconds after the first
  // row's exposure starts.
  double sample_offset_s(int v, double fraction) const;
  // The exposure's relative brightness for a view at a frame (auto-exposure steps).
  double exposure_factor(std::uint64_t frame, bool right_camera) const;
  // The terrain's hit, or a box's where one is nearer.
  Hit cast_scene(const Terrain::Origin& origin, const Vec3& dir) const;
  double radiance(const Hit& hit, double u_frac, double v_frac) const;
  // The surface texture in Texture's units (standard deviations of kTextureGain).
  double texture_at(double u_m, double v_m) const {
    return photo_ ? photo_->at(u_m, v_m) * kInvTextureGain : texture_->at(u_m, v_m);
  }
  static constexpr double kTextureGain = 0.25;  // texture std as a share of the mean brightness
  static constexpr double kInvTextureGain = 1.0 / kTextureGain;
  void render_rows(const PoseAtOffset& pose_at, int row_begin, int row_end, cv::Mat& left,
                   cv::Mat& right, cv::Mat& disparity) const;
  cv::Mat finish(const cv::Mat& radiance, const ViewImpairment& view, const cv::Mat& fixed_gain,
                 const cv::Mat& fixed_offset, double exposure, std::uint64_t noise_seed) const;

  Scene scene_;
  Terrain terrain_;
  std::vector<double> box_base_y_;  // per box: the floor height under its centre
  std::shared_ptr<const Texture> texture_;
  std::shared_ptr<const PhotoTexture> photo_;  // the real photograph, when the scene names one
  ViewRays left_rays_;
  ViewRays right_rays_;
  // Per view: each pixel's fixed gain (vignetting and PRNU) and fixed offset (DSNU), the
  // same in every frame as a real sensor's; empty when the view has none.
  cv::Mat left_gain_, right_gain_, left_offset_, right_offset_;
};

// Convenience for a single pair: builds a Renderer and renders the pose.
StereoPair render_pair(const Scene& scene, const CameraPose& pose, std::uint64_t frame = 0);

}  // namespace stepguard::scenegen
