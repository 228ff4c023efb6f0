#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/geometry/mount.h"
#include "pipeline/geometry/rectified_geometry.h"
#include "pipeline/hazards/dropoff_params.h"
#include "pipeline/hazards/hazard_report.h"

namespace stepguard {

// Algorithm 1's histogram over one band: counts of valid pixels by height below the
// camera along the floor's normal (kept in the configured mount's frame: the tracked floor
// at the configured camera height), in bins of DropOffParams::histogram_bin_m from 0 (heights
// above the camera fall in bin 0; the last bin holds everything deeper).
struct HeightHistogram {
  std::vector<std::uint32_t> counts;
  std::uint32_t valid = 0;   // pixels with depth
  std::uint32_t pixels = 0;  // pixels of the band inside the matchable columns and the corridor
};

// Valid pixels of the histogram lying deeper than t_g_m below the camera (Algorithm 1's
// cumulative histogram read at T_G).
std::uint64_t pixels_below(const HeightHistogram& histogram, double t_g_m, double bin_m);

// Algorithm 1, line 8: the share of valid pixels lying deeper than t_g_m below the camera,
// read off the cumulative histogram. 0 when the band has no valid pixel.
double share_below(const HeightHistogram& histogram, double t_g_m, double bin_m);

// Algorithm 1: a band holds a descending step when more than t_r of its valid pixels lie
// deeper than t_g_m.
bool sub_predict(const HeightHistogram& histogram, double t_g_m, double t_r, double bin_m);

// Algorithm 2, with unknown for a view too sparse to decide: danger when the lower band is
// positive, whatever the upper band says; warning when the upper band is; unknown when
// either band cannot be read (a safe floor must be seen, not assumed); safe otherwise.
DropOffState predict(bool lower_positive, bool lower_readable, bool upper_positive,
                     bool upper_readable);

// The seed descending-stair and curb classifier (descending-stairs-low-power-stereo.txt,
// section 4): heights below the camera plane from disparity and the camera tilt
// (eqs. 1-6), histograms of the lower and upper bands, Algorithms 1 and 2.
//
// The bands are the image rows whose flat-floor distance falls in [0, danger_distance_m)
// (lower) and [danger_distance_m, warning_distance_m) (upper); at the paper's mount they
// are the lower and upper halves of the image. Each row is read only where the floor lies
// within corridor_half_width_m of the camera's heading (the user's path; at the paper's
// mount, nearly the whole row). Buffers are sized at construction: classify() allocates
// nothing.
class DropOffClassifier {
 public:
  DropOffClassifier(const DropOffParams& params, const RectifiedGeometry& geometry,
                    const Mount& mount);

  // Moves the floor to a new camera pose (the ground tracker's estimate for the next
  // frame): the bands follow the floor distances and heights are taken along the new
  // normal. Returns false, keeping the previous pose, when a band would be too thin.
  // Allocates nothing.
  bool set_mount(const Mount& mount);
  const Mount& mount() const { return mount_; }

  // disparity16 is CV_16S in 1/16 px at the geometry's size; pixels below
  // min_valid_disparity16 carry no depth; only columns and rows inside roi are read.
  DropOffResult classify(const cv::Mat& disparity16, const cv::Rect& roi,
                         int min_valid_disparity16);

  // Whether classify() bins heights into the histograms' counts: training and evaluation
  // read them, the service does not. Off (the default), counts stay zero; valid and
  // pixels are kept either way.
  void set_histograms(bool on) { histograms_ = on; }

  // The histograms of the last classify(), for training and evaluation.
  const HeightHistogram& lower_histogram() const { return lower_; }
  const HeightHistogram& upper_histogram() const { return upper_; }

  // First and one-past-last image rows of each band.
  int lower_first_row() const { return lower_first_; }
  int lower_end_row() const { return lower_end_; }
  int upper_first_row() const { return upper_first_; }
  int upper_end_row() const { return upper_end_; }

  double t_gl_m() const { return t_gl_m_; }
  double t_gu_m() const { return t_gu_m_; }

 private:
  // The columns of each row whose floor lies within the corridor, for a pose.
  void set_corridor(const Mount& mount, const cv::Vec3d& down);

  DropOffParams params_;
  RectifiedGeometry geometry_;
  double t_gl_m_ = 0.0;
  double t_gu_m_ = 0.0;
  int upper_first_ = 0, upper_end_ = 0, lower_first_ = 0, lower_end_ = 0;
  Mount mount_;
  bool configured_ = false;
  bool histograms_ = false;
  double reference_height_m_;     // the constructor's camera height: heights are kept in its frame
  float height_offset_m_ = 0.0F;  // added to every height: reference - tracked camera height
  // height = (coefficient[v] + column_slope * u) * 16 / disparity16
  std::vector<float> height_coefficient_;
  float column_slope_ = 0.0F;
  std::vector<double> row_floor_distance_m_;
  std::vector<int> row_first_, row_end_;  // per row: the columns of the corridor
  std::vector<std::uint32_t> row_valid_;
  std::vector<std::uint32_t> row_below_;
  HeightHistogram lower_;
  HeightHistogram upper_;
  std::vector<std::uint32_t> lower_tally_, upper_tally_;  // counts, and one entry for no depth
};

}  // namespace stepguard
