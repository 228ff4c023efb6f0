#include "pipeline/hazards/staircase_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/geometry/angles.h"
#include "pipeline/geometry/ground_geometry.h"
#include "pipeline/geometry/plane_normal.h"

namespace stepguard {

namespace {

// A band of a step's width needs this many pixels for its edge to count.
constexpr std::uint32_t kMinBandPixels = 12;

// Regions of one height are one level when they lie together (section 4 joins the regions
// of a level by their connectivity, not by their height alone): when they touch (apart by
// a cell or two that did not read as horizontal), or lie side by side at the same distance
// and this close across: the pieces of a tread either side of a person on the stairs (30
// to 40 cm wide, their depth spread a little past their silhouette), or of a far tread
// seen as a strip at the top of the view. A table or a shelf at a tread's height beyond the
// top of a flight does not join it (it made the top step metres deep, and the widest
// level, whose axes give the stairs' direction, turned the flight by 70 degrees).
constexpr double kLevelTouchGapM = 0.1;
constexpr double kLevelJoinGapM = 0.5;
// A step is connected to the one below it (section 5.1's connectivity test). Going up their
// footprints meet (the riser between them has no depth; a cell or two next to it may not
// read as horizontal): 15 cm apart at most, so that a shelf or a box beside the top of a
// flight is not a step of it. Going down they are apart by the part of the lower tread
// hidden behind the nosing above it, less than a tread.
constexpr double kStepUpConnectGapM = 0.15;
constexpr double kStepDownConnectGapM = 0.5;

// The principal axes of a 2-D covariance: the unit eigenvector of the larger eigenvalue,
// and both eigenvalues.
struct Axes2 {
  double e1_f = 1.0, e1_l = 0.0;
  double large = 0.0, small = 0.0;
};

Axes2 principal_axes(double cff, double cfl, double cll) {
  const double mean = 0.5 * (cff + cll);
  const double half_diff = 0.5 * (cff - cll);
  const double root = std::sqrt(half_diff * half_diff + cfl * cfl);
  Axes2 a;
  a.large = mean + root;
  a.small = mean - root;
  const double angle = 0.5 * std::atan2(2.0 * cfl, cff - cll);
  a.e1_f = std::cos(angle);
  a.e1_l = std::sin(angle);
  return a;
}

}  // namespace

void StaircaseDetector::Box::add(double f, double l) {
  f_lo = std::min(f_lo, f);
  f_hi = std::max(f_hi, f);
  l_lo = std::min(l_lo, l);
  l_hi = std::max(l_hi, l);
}

void StaircaseDetector::Box::add(const Box& other) {
  f_lo = std::min(f_lo, other.f_lo);
  f_hi = std::max(f_hi, other.f_hi);
  l_lo = std::min(l_lo, other.l_lo);
  l_hi = std::max(l_hi, other.l_hi);
}

bool StaircaseDetector::Box::beside(const Box& other) const {
  const double overlap = std::min(f_hi, other.f_hi) - std::max(f_lo, other.f_lo);
  const double shorter = std::min(f_hi - f_lo, other.f_hi - other.f_lo);
  // (A cell's centres round the extents: 5 cm.)
  return overlap >= 0.5 * shorter - 0.05;
}

double StaircaseDetector::Box::gap(const Box& other) const {
  const double df = std::max({0.0, f_lo - other.f_hi, other.f_lo - f_hi});
  const double dl = std::max({0.0, l_lo - other.l_hi, other.l_lo - l_hi});
  return std::hypot(df, dl);
}

std::string_view to_string(StairDirection direction) {
  switch (direction) {
    case StairDirection::kNone:
      return "none";
    case StairDirection::kUp:
      return "up";
    case StairDirection::kDown:
      return "down";
    case StairDirection::kPossible:
      return "possible";
  }
  return "none";
}

StaircaseDetector::StaircaseDetector(const StaircaseParams& params,
                                     const RectifiedGeometry& geometry)
    : params_(params), geometry_(geometry) {
  cell_px_ =
      std::max(2, static_cast<int>(std::lround(params_.cell_px * geometry.size.height / 240.0)));
  cols_ = std::max(1, geometry.size.width / cell_px_);
  rows_ = std::max(1, geometry.size.height / cell_px_);
  column_x_.resize(static_cast<std::size_t>(geometry.size.width));
  for (int u = 0; u < geometry.size.width; ++u) {
    column_x_[static_cast<std::size_t>(u)] =
        static_cast<float>((u - geometry.cx_px) / geometry.fx_px);
  }
  const auto cells = static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_);
  cells_.resize(cells);
  horizontal_.resize(cells);
  surface_.resize(cells);
  cell_h_.resize(cells);
  cell_f_.resize(cells);
  cell_l_.resize(cells);
  label_.resize(cells);
  stack_.reserve(cells);
  regions_.reserve(cells);
  region_level_.reserve(cells);
  levels_.reserve(cells);
  floor_beside_.reserve(cells);
  floor_sum_.reserve(cells);
  floor_weight_.reserve(cells);
  wanted_.reserve(cells);
  projections_.reserve(cells);
  histogram_.resize(kMaxBands *
                    (static_cast<std::size_t>(200.0 * (params_.max_range_m + 1.0)) + 1));
}

StaircaseModel StaircaseDetector::detect(const cv::Mat& disparity16, const cv::Rect& roi,
                                         int min_valid_disparity16, const Mount& floor) {
  std::fill(cells_.begin(), cells_.end(), Cell{});
  // Every pixel in the floor's frame, as the obstacle detector takes it: Z (n . r) below the
  // camera, Z (f . r) ahead and Z (l . r) to the right, for the ray r = (x, y, 1).
  const cv::Vec3d down = floor_down(floor);
  const cv::Vec3d forward = cv::normalize(cv::Vec3d(0.0, 0.0, 1.0) - down[2] * down);
  const cv::Vec3d lateral = down.cross(forward);
  const double depth_k = geometry_.fx_px * geometry_.baseline_m * 16.0;
  const double area_k = 1.0 / (geometry_.fx_px * geometry_.fx_px);
  const double h_cam = floor.camera_height_m;
  const int min_d16 = std::max(1, min_valid_disparity16);
  const cv::Rect area = roi & cv::Rect(0, 0, cols_ * cell_px_, rows_ * cell_px_);
  for (int v = area.y; v < area.y + area.height; ++v) {
    const double y = (v - geometry_.cy_px) / geometry_.fy_px;
    const double n_row = down[1] * y + down[2], f_row = forward[1] * y + forward[2],
                 l_row = lateral[1] * y + lateral[2];
    const auto* row = disparity16.ptr<std::int16_t>(v);
    Cell* cell_row = &cells_[static_cast<std::size_t>((v / cell_px_) * cols_)];
    // Cell by cell, so that no pixel pays an integer division for its cell (the Cortex-A8
    // has no integer divider; the depth's floating-point reciprocal remains).
    for (int c = area.x / cell_px_; c * cell_px_ < area.x + area.width; ++c) {
      Cell& cell = cell_row[c];
      const int to = std::min((c + 1) * cell_px_, area.x + area.width);
      for (int u = std::max(c * cell_px_, area.x); u < to; ++u) {
        const int d16 = row[u];
        if (d16 < min_d16) {
          continue;
        }
        const double z = depth_k / d16;
        const double x = column_x_[static_cast<std::size_t>(u)];
        const double h = h_cam - z * (down[0] * x + n_row);
        const double f = z * (forward[0] * x + f_row);
        const double l = z * (lateral[0] * x + l_row);
        cell.n += 1.0;
        cell.f += f;
        cell.l += l;
        cell.h += h;
        cell.ff += f * f;
        cell.fl += f * l;
        cell.ll += l * l;
        cell.fh += f * h;
        cell.lh += l * h;
        cell.hh += h * h;
        // The footprint on a horizontal surface: a pixel covers (Z / f)^2 facing the
        // camera, and 1 / (n . r) times that on a tread seen obliquely (a far tread seen at
        // a grazing angle is larger than its pixels suggest).
        const double below = std::max(h_cam - h, 0.05);
        cell.area_m2 += static_cast<float>(z * z * area_k * z / below);
      }
    }
  }
  disparity16_ = &disparity16;
  area_ = area;
  min_d16_ = min_d16;
  down_ = down;
  forward_ = forward;
  lateral_ = lateral;
  camera_height_m_ = h_cam;
  fit_cells(floor);
  grow_regions();
  form_levels();
  Chain up_chain, down_chain;
  const StaircaseModel up = model_chain(+1, up_chain);
  const StaircaseModel down_model = model_chain(-1, down_chain);
  // One staircase is told: the one with more steps in view, the nearer on a tie.
  const bool down_wins =
      down_model.steps > up.steps || (down_model.steps == up.steps && down_model.steps > 0 &&
                                      down_model.distance_m < up.distance_m);
  classify_levels(up_chain, down_chain);
  return down_wins ? down_model : up;
}

void StaircaseDetector::fit_cells(const Mount& /*floor*/) {
  // Section 4's plane classification by the normal against the floor's: within
  // horizontal_deg of up, horizontal (floor, step or a table top: the levels decide);
  // within vertical_deg of level, vertical (a wall, or a riser: "walls" in the paper's
  // sense, a vertical plane); planar but neither, or not planar, an obstacle.
  const double max_slope = std::tan(params_.horizontal_deg / kDegreesPerRadian);
  const double sin_vertical = std::sin(params_.vertical_deg / kDegreesPerRadian);
  const double max_off_plane = params_.level_tolerance_m * params_.level_tolerance_m / 4.0;
  const double min_points = 0.5 * cell_px_ * cell_px_;
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const Cell& c = cells_[i];
    horizontal_[i] = 0;
    surface_[i] = SurfaceClass::kNone;
    if (c.n < min_points) {
      continue;
    }
    const double mf = c.f / c.n, ml = c.l / c.n, mh = c.h / c.n;
    const double cff = c.ff / c.n - mf * mf, cfl = c.fl / c.n - mf * ml, cll = c.ll / c.n - ml * ml;
    const double cfh = c.fh / c.n - mf * mh, clh = c.lh / c.n - ml * mh;
    const double chh = c.hh / c.n - mh * mh;
    cell_h_[i] = mh;
    cell_f_[i] = mf;
    cell_l_[i] = ml;
    if (std::hypot(mf, ml) > params_.max_range_m) {
      continue;  // too far to model
    }
    const PlaneNormal plane = plane_normal(cff, cfl, cfh, cll, clh, chh);
    // A plane, not points on a line (a riser seen edge on) nor noise.
    const bool planar =
        plane.off_plane_var <= max_off_plane && plane.middle_var > 4.0 * plane.off_plane_var;
    const bool vertical = planar && plane.n_h <= sin_vertical;
    // A cell too noisy to be a plane says nothing (kNone): on a far floor it is the depth's
    // noise, not evidence of an obstacle; the paper's "arbitrary obstacles" are regions,
    // which the obstacle detector (pipeline/hazards/obstacle_detector.h) finds by height.
    if (planar) {
      surface_[i] = vertical ? SurfaceClass::kWall : SurfaceClass::kObstacle;
    }
    // Horizontal by the fit of height over the ground, whose residual is in height: the
    // depth's noise, large along the ray on a far tread seen at a grazing angle, tilts a
    // total-least-squares normal there but hardly moves the heights. That fit cannot tell
    // a vertical patch, though (its height is no function of its ground position, and its
    // footprint on the ground a line: the slope comes out as noise); the normal does.
    const double det = cff * cll - cfl * cfl;
    if (vertical || det <= 1e-12) {
      continue;
    }
    const double a = (cll * cfh - cfl * clh) / det;
    const double b = (cff * clh - cfl * cfh) / det;
    const double residual = chh - (a * cfh + b * clh);
    if (a * a + b * b <= max_slope * max_slope && residual <= max_off_plane) {
      horizontal_[i] = 1;  // floor, step or obstacle: its level says (classify_levels)
      surface_[i] = SurfaceClass::kNone;
    }
  }
}

void StaircaseDetector::classify_levels(const Chain& up, const Chain& down) {
  const auto in = [](const Chain& chain, int level) {
    return std::find(chain.levels.begin(), chain.levels.begin() + chain.n, level) !=
           chain.levels.begin() + chain.n;
  };
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    if (!horizontal_[i] || label_[i] < 0) {
      continue;
    }
    const int level = region_level_[static_cast<std::size_t>(label_[i])];
    if (level < 0) {
      continue;  // a region too small or not planar: noise, kNone
    }
    if (in(up, level) || in(down, level)) {
      surface_[i] = SurfaceClass::kStep;
    } else if (std::abs(levels_[static_cast<std::size_t>(level)].height_m) <=
               params_.level_tolerance_m) {
      surface_[i] = SurfaceClass::kFloor;  // the tracked floor's height, in any piece
    } else {
      surface_[i] = SurfaceClass::kObstacle;  // horizontal, but no step: a table, a box top
    }
  }
}

void StaircaseDetector::grow_regions() {
  // Region growing over the grid (section 4): from each unlabelled horizontal cell, its
  // 4-neighbours of about its height join, and theirs, while they stay within
  // level_tolerance_m of the seed.
  std::fill(label_.begin(), label_.end(), -1);
  regions_.clear();
  const double step = params_.level_tolerance_m / 2.0;
  for (int seed = 0; seed < rows_ * cols_; ++seed) {
    if (!horizontal_[static_cast<std::size_t>(seed)] ||
        label_[static_cast<std::size_t>(seed)] >= 0) {
      continue;
    }
    const auto id = static_cast<std::int32_t>(regions_.size());
    const double seed_h = cell_h_[static_cast<std::size_t>(seed)];
    Region region;
    stack_.clear();
    stack_.push_back(seed);
    label_[static_cast<std::size_t>(seed)] = id;
    while (!stack_.empty()) {
      const int i = stack_.back();
      stack_.pop_back();
      const auto ui = static_cast<std::size_t>(i);
      const Cell& c = cells_[ui];
      region.w += c.n;
      region.f += c.f;
      region.l += c.l;
      region.h += c.h;
      region.hh += c.hh;
      region.ff += c.ff;
      region.fl += c.fl;
      region.ll += c.ll;
      region.area_m2 += static_cast<double>(c.area_m2);
      const int r = i / cols_, col = i % cols_;
      region.col_min = std::min(region.col_min, col);
      region.col_max = std::max(region.col_max, col);
      region.box.add(cell_f_[ui], cell_l_[ui]);
      const int neighbours[4] = {r > 0 ? i - cols_ : -1, r + 1 < rows_ ? i + cols_ : -1,
                                 col > 0 ? i - 1 : -1, col + 1 < cols_ ? i + 1 : -1};
      for (const int j : neighbours) {
        if (j < 0) {
          continue;
        }
        const auto uj = static_cast<std::size_t>(j);
        if (horizontal_[uj] && label_[uj] < 0 && std::abs(cell_h_[uj] - cell_h_[ui]) <= step &&
            std::abs(cell_h_[uj] - seed_h) <= params_.level_tolerance_m) {
          label_[uj] = id;
          stack_.push_back(j);
        }
      }
    }
    regions_.push_back(region);
  }
}

void StaircaseDetector::form_levels() {
  // Planar regions of one height (within level_tolerance_m) that lie together (within
  // kLevelJoinGapM) are one level: a tread split by an occlusion (a person on the stairs)
  // is still one step, and a table top at a tread's height across the room is a level of
  // its own (joined, it made the tread metres wide and turned the stairs' direction). The
  // floor is the largest level at 0.
  levels_.clear();
  region_level_.assign(regions_.size(), -1);
  for (std::size_t r = 0; r < regions_.size(); ++r) {
    const Region& region = regions_[r];
    if (region.area_m2 < params_.min_level_area_m2 / 4.0) {
      continue;
    }
    const double h = region.h / region.w;
    const double spread = std::sqrt(std::max(0.0, region.hh / region.w - h * h));
    if (spread > params_.level_tolerance_m) {
      continue;  // the planar test: a curved or sloping surface, not a tread
    }
    int level = -1;
    for (std::size_t k = 0; k < levels_.size(); ++k) {
      const double gap = levels_[k].box.gap(region.box);
      if (std::abs(levels_[k].height_m - h) <= params_.level_tolerance_m &&
          (gap <= kLevelTouchGapM ||
           (gap <= kLevelJoinGapM && levels_[k].box.beside(region.box)))) {
        level = static_cast<int>(k);
        break;
      }
    }
    if (level < 0) {
      level = static_cast<int>(levels_.size());
      levels_.push_back(Level{});
    }
    Level& l = levels_[static_cast<std::size_t>(level)];
    const double w = l.sum_w + region.w;
    l.height_m = (l.height_m * l.sum_w + region.h) / w;
    l.forward_m = (l.forward_m * l.sum_w + region.f) / w;
    l.lateral_m = (l.lateral_m * l.sum_w + region.l) / w;
    l.ff += region.ff;
    l.fl += region.fl;
    l.ll += region.ll;
    l.sum_w = w;
    l.area_m2 += region.area_m2;
    l.col_min = std::min(l.col_min, region.col_min);
    l.col_max = std::max(l.col_max, region.col_max);
    l.box.add(region.box);
    region_level_[r] = level;
  }
}

double StaircaseDetector::quantile(int level, double a_f, double a_l, double share, double b_f,
                                   double b_l, double b_lo, double b_hi) const {
  projections_.clear();
  for (std::size_t i = 0; i < label_.size(); ++i) {
    const int region = label_[i];
    const double b = cell_f_[i] * b_f + cell_l_[i] * b_l;
    if (region >= 0 && region_level_[static_cast<std::size_t>(region)] == level && b >= b_lo &&
        b <= b_hi) {
      projections_.push_back(static_cast<float>(cell_f_[i] * a_f + cell_l_[i] * a_l));
    }
  }
  if (projections_.empty()) {
    return std::numeric_limits<double>::quiet_NaN();  // no cell: no coordinate
  }
  const auto k = static_cast<std::size_t>(share * static_cast<double>(projections_.size() - 1));
  std::nth_element(projections_.begin(), projections_.begin() + static_cast<std::ptrdiff_t>(k),
                   projections_.end());
  return static_cast<double>(projections_[k]);
}

void StaircaseDetector::floor_beside_levels(int sign, double floor_h, double lo, double hi) const {
  // For each level that could be a first step, the mean height of the floor's cells just
  // before it, across its width: up to kFloorBesideUpM before its near edge going up (the
  // riser's foot), up to kFloorBesideDownM going down (the floor's end lies a hidden strip
  // of the tread before the tread's visible start).
  constexpr double kFloorBesideUpM = 0.3, kFloorBesideDownM = 0.6;
  const double reach = sign > 0 ? kFloorBesideUpM : kFloorBesideDownM;
  const double min_points = 2.0 * cell_px_ * cell_px_;  // two cells' worth
  floor_beside_.assign(levels_.size(), std::numeric_limits<double>::quiet_NaN());
  floor_sum_.assign(levels_.size(), 0.0);
  floor_weight_.assign(levels_.size(), 0.0);
  wanted_.clear();
  for (std::size_t k = 0; k < levels_.size(); ++k) {
    const double rise = sign * (levels_[k].height_m - floor_h);
    if (levels_[k].area_m2 >= params_.min_level_area_m2 && rise >= lo - params_.level_tolerance_m &&
        rise <= hi + params_.level_tolerance_m) {
      wanted_.push_back(static_cast<std::int32_t>(k));
    }
  }
  if (wanted_.empty()) {
    return;
  }
  for (std::size_t i = 0; i < label_.size(); ++i) {
    if (!horizontal_[i] || label_[i] < 0) {
      continue;
    }
    const int level = region_level_[static_cast<std::size_t>(label_[i])];
    if (level < 0 ||
        std::abs(levels_[static_cast<std::size_t>(level)].height_m) > params_.level_tolerance_m) {
      continue;  // not the floor
    }
    for (const std::int32_t k : wanted_) {
      const Box& box = levels_[static_cast<std::size_t>(k)].box;
      if (cell_l_[i] >= box.l_lo && cell_l_[i] <= box.l_hi && cell_f_[i] <= box.f_lo &&
          cell_f_[i] >= box.f_lo - reach) {
        floor_sum_[static_cast<std::size_t>(k)] += cells_[i].h;
        floor_weight_[static_cast<std::size_t>(k)] += cells_[i].n;
      }
    }
  }
  for (const std::int32_t k : wanted_) {
    const auto uk = static_cast<std::size_t>(k);
    if (floor_weight_[uk] >= min_points) {
      floor_beside_[uk] = floor_sum_[uk] / floor_weight_[uk];
    }
  }
}

StaircaseModel StaircaseDetector::model_chain(int sign, Chain& out) const {
  StaircaseModel model;
  out.n = 0;
  // The floor: the level nearest height 0 (the tracked floor), if seen.
  double floor_h = 0.0;
  int floor_level = -1;
  for (std::size_t k = 0; k < levels_.size(); ++k) {
    const Level& l = levels_[k];
    if (std::abs(l.height_m) <= params_.level_tolerance_m &&
        l.area_m2 >= params_.min_level_area_m2 &&
        (floor_level < 0 || l.area_m2 > levels_[static_cast<std::size_t>(floor_level)].area_m2)) {
      floor_h = l.height_m;
      floor_level = static_cast<int>(k);
    }
  }
  // Chain levels from the floor by risers within the code's band (section 5.1), bottom-up:
  // the paper takes the step candidates by height, each connected to the level below it.
  const double lo = params_.riser_min_m - params_.riser_tolerance_m / 2.0;
  const double hi = params_.riser_max_m + params_.riser_tolerance_m / 2.0;
  floor_beside_levels(sign, floor_h, lo, hi);
  int chain[16];
  int n = 0;
  double previous_h = floor_h;
  const Level* previous = nullptr;  // the floor: a first step stands on it wherever it is
  const double connect_gap = sign > 0 ? kStepUpConnectGapM : kStepDownConnectGapM;
  // The rise of a level from the step below it; a first step's from the floor beside it
  // (section 5.1: the first step is connected to the floor), where that is seen: the floor's
  // level as a whole may lie a centimetre or two off under a slightly wrong roll or tilt,
  // which is a fifth of a low riser.
  const auto rise_of = [&](std::size_t k) {
    const double base = n == 0 && std::isfinite(floor_beside_[k]) ? floor_beside_[k] : previous_h;
    return sign * (levels_[k].height_m - base);
  };
  // The risers of a flight are equal (the building codes allow them 1 cm apart): from the
  // second step on, a rise further than H_tol from the flight's riser so far (each is
  // measured within H_tol/2) is none of its steps. With risers from 7 cm, a strip of a
  // riser read as horizontal at the top of the view (the matcher's window smears a grazing
  // tread into it) lay 7 cm above the tread below a 17 cm riser and was taken for a step.
  const auto candidate = [&](std::size_t k) {
    const Level& l = levels_[k];
    const double rise = rise_of(k);
    const bool even =
        n == 0 || std::abs(rise - sign * (previous_h - floor_h) / n) <= params_.riser_tolerance_m;
    return rise >= lo && rise <= hi && even && l.area_m2 >= params_.min_level_area_m2 &&
           (previous == nullptr || previous->box.gap(l.box) <= connect_gap);
  };
  for (;;) {
    // The next step is the lowest candidate, not the largest: with risers under half the
    // band (10 cm ones in a band up to 21.5 cm) the step after it is a candidate too, and
    // the larger, so taking the largest skipped every other step and read the risers double.
    double lowest = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < levels_.size(); ++k) {
      if (candidate(k)) {
        lowest = std::min(lowest, rise_of(k));
      }
    }
    // Of the candidates less than a riser above the lowest (two levels so close cannot both
    // be steps: one is a strip of a riser, or noise, at a height between two treads), the
    // largest: the tread.
    int best = -1;
    for (std::size_t k = 0; k < levels_.size(); ++k) {
      if (candidate(k) && rise_of(k) < lowest + lo &&
          (best < 0 || levels_[k].area_m2 > levels_[static_cast<std::size_t>(best)].area_m2)) {
        best = static_cast<int>(k);
      }
    }
    if (best < 0 || n == 16) {
      break;
    }
    if (n == 0 && std::isfinite(floor_beside_[static_cast<std::size_t>(best)])) {
      floor_h = floor_beside_[static_cast<std::size_t>(best)];  // the flight's own floor
    }
    chain[n++] = best;
    previous = &levels_[static_cast<std::size_t>(best)];
    previous_h = previous->height_m;
  }
  if (n == 0) {
    return model;
  }
  // The PCA of each level's footprint (section 5.2): the widest gives the width and the
  // stairs' direction, its second component, pointing away from the user.
  double best_width = 0.0;
  double dir_f = 1.0, dir_l = 0.0;
  // Steps whose cells reach both sides of the view (within three cells, which the
  // matcher's window and the grid round off) are cut off by it: as wide as they show at
  // the least.
  const int first_col = area_.x / cell_px_ + 3;
  const int last_col = (area_.x + area_.width - 1) / cell_px_ - 3;
  int col_min = cols_, col_max = -1;
  for (int i = 0; i < n; ++i) {
    const Level& l = levels_[static_cast<std::size_t>(chain[i])];
    col_min = std::min(col_min, l.col_min);
    col_max = std::max(col_max, l.col_max);
    const double cff = l.ff / l.sum_w - l.forward_m * l.forward_m;
    const double cfl = l.fl / l.sum_w - l.forward_m * l.lateral_m;
    const double cll = l.ll / l.sum_w - l.lateral_m * l.lateral_m;
    const Axes2 axes = principal_axes(cff, cfl, cll);
    const double width = quantile(chain[i], axes.e1_f, axes.e1_l, 0.97) -
                         quantile(chain[i], axes.e1_f, axes.e1_l, 0.03);
    if (width > best_width) {
      best_width = width;
      dir_f = -axes.e1_l;  // the second component: e1 turned a quarter
      dir_l = axes.e1_f;
    }
  }
  const Level& first_level = levels_[static_cast<std::size_t>(chain[0])];
  if (dir_f * first_level.forward_m + dir_l * first_level.lateral_m < 0.0) {
    dir_f = -dir_f;
    dir_l = -dir_l;
  }
  // A single step must show min_step_width_m (a box top may look like one); a flight of two
  // or more, min_flight_width_m (a narrow flight is 0.6 m wide). A flight down, below the
  // floor where no box top is, may be cut off by a narrow view: looking down from its top, a
  // 35 degree view spans about 0.5 m of it. (Its steps together reach both sides; each may
  // not, one cut off left, one right. Half the width still shows.)
  const bool cut_off_flight_down = sign < 0 && n >= 2 && col_min <= first_col &&
                                   col_max >= last_col &&
                                   best_width >= params_.min_step_width_m / 2.0;
  const double min_width = n >= 2 ? params_.min_flight_width_m : params_.min_step_width_m;
  if (best_width < min_width && !cut_off_flight_down) {
    return model;  // a box top, or a strip of noise
  }
  // Risers: the least-squares slope of height over level number through the floor.
  double kh = 0.0, kk = 0.0;
  for (int i = 0; i < n; ++i) {
    const double k = i + 1;
    kh += k * sign * (levels_[static_cast<std::size_t>(chain[i])].height_m - floor_h);
    kk += k * k;
  }
  // Step edges along the direction: near edges going up, far edges going down. Each pair
  // of consecutive steps is compared over the stretch of width both show, so that a step
  // cut off by the image's border (stairs seen side-on) does not move its edge.
  const double edge_share = sign > 0 ? 0.03 : 0.97;
  const double across_f = -dir_l, across_l = dir_f;
  // Pairs are weighted by the pixels of their smaller step: a tread seen at a grazing
  // angle near the top of the view spans a few rows, which the matcher's window smears
  // into the risers around it.
  double tread_sum = 0.0, tread_weight = 0.0;
  for (int i = 0; i + 1 < n; ++i) {
    const double weight = std::min(levels_[static_cast<std::size_t>(chain[i])].sum_w,
                                   levels_[static_cast<std::size_t>(chain[i + 1])].sum_w);
    const double w_lo = std::max(quantile(chain[i], across_f, across_l, 0.03),
                                 quantile(chain[i + 1], across_f, across_l, 0.03));
    const double w_hi = std::min(quantile(chain[i], across_f, across_l, 0.97),
                                 quantile(chain[i + 1], across_f, across_l, 0.97));
    if (!(w_lo < w_hi)) {
      continue;  // the two steps show no width in common: no edge to compare (NaN too)
    }
    // Band by band across the stairs, and the median of the bands' treads: a person on
    // the stairs moves the edges in the bands beside them (the matcher spreads their depth
    // past their silhouette), not in the others (section 5: partial occlusion).
    double near[kMaxBands], far[kMaxBands], treads[kMaxBands];
    pixel_quantiles(chain[i], dir_f, dir_l, edge_share, across_f, across_l, w_lo, w_hi, kMaxBands,
                    kMinBandPixels, near);
    pixel_quantiles(chain[i + 1], dir_f, dir_l, edge_share, across_f, across_l, w_lo, w_hi,
                    kMaxBands, kMinBandPixels, far);
    int banded = 0;
    for (int k = 0; k < kMaxBands; ++k) {
      if (std::isfinite(near[k]) && std::isfinite(far[k])) {
        treads[banded++] = far[k] - near[k];
      }
    }
    double tread = std::numeric_limits<double>::quiet_NaN();
    if (banded >= 3) {
      std::nth_element(treads, treads + banded / 2, treads + banded);
      tread = treads[banded / 2];
      if (banded % 2 == 0) {
        tread = 0.5 * (tread + *std::max_element(treads, treads + banded / 2));
      }
    } else {
      tread =
          pixel_quantile(chain[i + 1], dir_f, dir_l, edge_share, across_f, across_l, w_lo, w_hi) -
          pixel_quantile(chain[i], dir_f, dir_l, edge_share, across_f, across_l, w_lo, w_hi);
    }
    if (!std::isfinite(tread)) {
      continue;
    }
    tread_sum += weight * tread;
    tread_weight += weight;
  }
  model.direction = sign > 0 ? StairDirection::kUp : StairDirection::kDown;
  model.steps = n;
  model.riser_m = kh / kk;
  model.tread_m = tread_weight > 0.0 ? tread_sum / tread_weight : 0.0;
  model.width_m = best_width;
  // The first step's edge: its riser's foot going up; going down, the floor's end (the
  // first tread's visible strip begins further on, behind the edge that hides its start).
  model.distance_m = pixel_quantile(chain[0], dir_f, dir_l, 0.03, 0.0, 0.0, -1.0, 1.0);
  if (!std::isfinite(model.distance_m)) {
    return StaircaseModel{};  // a level without pixels cannot be a step
  }
  if (sign < 0 && floor_level >= 0) {
    const double w_lo = quantile(chain[0], across_f, across_l, 0.03);
    const double w_hi = quantile(chain[0], across_f, across_l, 0.97);
    const double floor_end =
        pixel_quantile(floor_level, dir_f, dir_l, 0.97, across_f, across_l, w_lo, w_hi);
    if (std::isfinite(floor_end)) {
      model.distance_m = floor_end;  // else no floor beside the flight: its first strip
    }
  }
  model.bearing_deg = std::atan2(first_level.lateral_m, first_level.forward_m) * kDegreesPerRadian;
  model.yaw_deg = std::atan2(dir_l, dir_f) * kDegreesPerRadian;
  std::copy_n(chain, n, out.levels.begin());
  out.n = n;
  return model;
}

}  // namespace stepguard
