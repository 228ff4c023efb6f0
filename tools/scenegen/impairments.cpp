#include "tools/scenegen/impairments.h"

#include <cmath>

#include "tools/scenegen/scene.h"

namespace stepguard::scenegen {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) {
    throw SceneError(what);
  }
}

bool within(double v, double lo, double hi) {
  return std::isfinite(v) && v >= lo && v <= hi;
}

// The ranges keep a view recognisable as the rig's: beyond them the renderer's camera is
// another camera, not an impaired one.
void validate_view(const ViewImpairment& view, const std::string& where) {
  require(within(view.k1, -0.5, 0.5) && within(view.k2, -0.5, 0.5),
          where + ".k1 and .k2 must be within -0.5..0.5");
  require(within(view.p1, -0.05, 0.05) && within(view.p2, -0.05, 0.05),
          where + ".p1 and .p2 must be within -0.05..0.05");
  require(within(view.focal_scale, 0.8, 1.25), where + ".focal_scale must be within 0.8..1.25");
  require(within(view.cx_px, -100.0, 100.0) && within(view.cy_px, -100.0, 100.0),
          where + ".cx_px and .cy_px must be within -100..100");
  require(within(view.roll_deg, -10.0, 10.0), where + ".roll_deg must be within -10..10");
  require(within(view.gain, 0.05, 20.0), where + ".gain must be within 0.05..20");
  require(within(view.gamma, 0.2, 5.0), where + ".gamma must be within 0.2..5");
  require(within(view.black_level, -64.0, 64.0), where + ".black_level must be within -64..64");
  require(within(view.vignetting, 0.0, 0.9), where + ".vignetting must be within 0..0.9");
  require(within(view.prnu, 0.0, 0.5), where + ".prnu must be within 0..0.5");
  require(within(view.dsnu_grey, 0.0, 64.0), where + ".dsnu_grey must be within 0..64");
}

void scale_view(ViewImpairment& view, double scale) {
  view.cx_px *= scale;
  view.cy_px *= scale;
}

}  // namespace

void validate(const Impairments& impairments) {
  validate_view(impairments.left, "impairments.left");
  validate_view(impairments.right, "impairments.right");
  const SensorNoise& noise = impairments.noise;
  require(noise.full_well_e == 0.0 || within(noise.full_well_e, 100.0, 1.0e6),
          "impairments.noise.full_well_e must be 0 (none) or within 100..1000000");
  require(within(noise.read_noise_e, 0.0, 1000.0),
          "impairments.noise.read_noise_e must be within 0..1000");
  require(noise.read_noise_e == 0.0 || noise.full_well_e > 0.0,
          "impairments.noise.read_noise_e needs impairments.noise.full_well_e");
  const ExposureSteps& steps = impairments.exposure_steps;
  require(within(steps.every_s, 0.0, 3600.0),
          "impairments.exposure_steps.every_s must be within 0..3600 (0: none)");
  require(within(steps.step, -0.9, 4.0), "impairments.exposure_steps.step must be within -0.9..4");
  require(steps.right_lag_frames >= 0 && steps.right_lag_frames <= 100,
          "impairments.exposure_steps.right_lag_frames must be within 0..100");
  require(within(impairments.exposure_s, 0.0, 0.2), "impairments.exposure_s must be within 0..0.2");
  require(impairments.blur_samples >= 1 && impairments.blur_samples <= 32,
          "impairments.blur_samples must be within 1..32");
  require(within(impairments.readout_s, 0.0, 0.2), "impairments.readout_s must be within 0..0.2");
  const std::vector<int>& crop = impairments.texture_crop_px;
  require(crop.empty() ||
              (crop.size() == 4 && crop[0] >= 0 && crop[1] >= 0 && crop[2] >= 16 && crop[3] >= 16),
          "impairments.texture_crop_px must be [x, y, width, height], at least 16 x 16");
  require(within(impairments.texture_m_per_px, 1.0e-4, 0.1),
          "impairments.texture_m_per_px must be within 0.0001..0.1");
}

void scale_pixels(Impairments& impairments, double scale) {
  scale_view(impairments.left, scale);
  scale_view(impairments.right, scale);
}

}  // namespace stepguard::scenegen
