#pragma once

#include <string>
#include <vector>

namespace stepguard::scenegen {

// One camera's departure from the ideal rig its calibration describes: what real rigs do
// that the renderer's perfect one does not (issue 23). All zero and all gains 1: the ideal
// camera. Pixel figures are at the rig's resolution.
//
// The distortion polynomial is Brown-Conrady's (OpenCV's k1, k2, p1, p2), applied here in
// the direction pixel to ray: the ray through a pixel is the distorted image of its
// normalised coordinates. That is the inverse of OpenCV's convention, which needs no
// iteration per ray; for residuals this small the two differ only in second-order terms,
// and either is a distortion the calibration does not know about.
struct ViewImpairment {
  double k1 = 0.0;  // residual radial distortion, r^2 term (normalised coordinates)
  double k2 = 0.0;  // residual radial distortion, r^4 term
  double p1 = 0.0;  // residual tangential distortion
  double p2 = 0.0;
  double focal_scale = 1.0;  // the camera's true focal length over the calibrated one
  double cx_px = 0.0;        // true principal point minus the calibrated one, columns
  double cy_px = 0.0;        // and rows: a row offset between the views, constant
  double roll_deg = 0.0;     // turned about its optical axis: a row offset across the image

  double gain = 1.0;         // sensor gain (0.75: this view 25 % darker)
  double gamma = 1.0;        // output = input^(1/gamma), input and output on 0..1
  double black_level = 0.0;  // grey levels added before the gamma
  double vignetting = 0.0;   // share of the brightness lost in the image corners
  double prnu = 0.0;         // fixed-pattern gain noise: standard deviation as a share
  double dsnu_grey = 0.0;    // fixed-pattern offset noise: standard deviation, grey levels
};

// Temporal sensor noise as a real CMOS sensor makes it: shot noise from the electrons
// collected (Poisson, so it grows with the square root of the brightness) and read noise.
struct SensorNoise {
  double full_well_e = 0.0;   // electrons at white (grey 255); 0: no shot noise
  double read_noise_e = 0.0;  // electrons rms per pixel and frame
};

// Auto-exposure that changes in steps, each camera on its own: every every_s the exposure
// of both changes by step (alternately up and down), the right one right_lag_frames later.
struct ExposureSteps {
  double every_s = 0.0;  // 0: none
  double step = 0.0;     // relative change at a step (0.2: 20 % brighter, then back)
  int right_lag_frames = 1;
};

// Everything that makes the rig a real one. The default: the ideal rig.
struct Impairments {
  ViewImpairment left;
  ViewImpairment right;
  SensorNoise noise;
  ExposureSteps exposure_steps;
  // Motion blur: the shutter is open this long, and the walk's motion during it smears
  // the image (0: an instantaneous exposure). blur_samples poses span it.
  double exposure_s = 0.0;
  int blur_samples = 4;
  // Rolling shutter: the rows are exposed one after the other, the last readout_s after
  // the first, so a turning or moving rig skews the image (0: a global shutter).
  double readout_s = 0.0;
  // A real photograph (any image OpenCV reads, e.g. from ../shared/data) tiles the floors,
  // steps and boxes instead of the procedural texture; empty: procedural.
  std::string texture_image;
  std::vector<int> texture_crop_px;  // [x, y, width, height] of it; empty: the whole image
  double texture_m_per_px = 0.001;   // the photograph's scale on the surfaces
};

// Throws SceneError naming the first impairment field out of range.
void validate(const Impairments& impairments);

// Scales the pixel-valued fields when the rig's height changes by scale (set_resolution),
// so that an impairment means the same rig at every resolution.
void scale_pixels(Impairments& impairments, double scale);

}  // namespace stepguard::scenegen
