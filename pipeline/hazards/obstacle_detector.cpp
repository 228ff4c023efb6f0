#include "pipeline/hazards/obstacle_detector.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "pipeline/geometry/angles.h"
#include "pipeline/geometry/ground_geometry.h"

namespace stepguard {

ObstacleDetector::ObstacleDetector(const ObstacleParams& params, const RectifiedGeometry& geometry)
    : params_(params), geometry_(geometry) {
  params_.sectors = std::clamp(params_.sectors, 1, ObstacleReport::kMaxSectors);
  params_.field_deg = std::clamp(params_.field_deg, 1.0, 170.0);
  rings_ = std::max(1, static_cast<int>(std::ceil(params_.max_range_m / kRingM)));
  columns_ = params_.sectors * kColumnsPerSector;
  column_x_.resize(static_cast<std::size_t>(geometry.size.width));
  for (int u = 0; u < geometry.size.width; ++u) {
    column_x_[static_cast<std::size_t>(u)] =
        static_cast<float>((u - geometry.cx_px) / geometry.fx_px);
  }
  column_tan_edges_.resize(static_cast<std::size_t>(columns_) + 1);
  const double half = params_.field_deg / 2.0;
  for (int c = 0; c <= columns_; ++c) {
    const double bearing = -half + params_.field_deg * c / columns_;
    column_tan_edges_[static_cast<std::size_t>(c)] =
        static_cast<float>(std::tan(bearing / kDegreesPerRadian));
  }
  const auto cells = static_cast<std::size_t>(rings_) * static_cast<std::size_t>(columns_);
  cells_.resize(cells);
  label_.resize(cells);
  stack_.reserve(cells);
  cluster_area_.resize(cells);
  cluster_height_.resize(cells);
}

ObstacleReport ObstacleDetector::detect(const cv::Mat& disparity16, const cv::Rect& roi,
                                        int min_valid_disparity16, const Mount& floor) {
  ObstacleReport report;
  report.sectors = params_.sectors;
  const double sector_deg = params_.field_deg / params_.sectors;
  for (int s = 0; s < params_.sectors; ++s) {
    ObstacleSector& sector = report.sector[static_cast<std::size_t>(s)];
    sector.bearing_min_deg = -params_.field_deg / 2.0 + s * sector_deg;
    sector.bearing_max_deg = sector.bearing_min_deg + sector_deg;
  }
  std::fill(cells_.begin(), cells_.end(), Cell{});

  // The floor frame in camera axes: down along the normal, forward along the floor, and
  // lateral to the right (ground_point's axes). A pixel's ray r = (x, y, 1) at depth Z lies
  // Z (n . r) below the camera, Z (f . r) ahead and Z (l . r) to the right.
  const cv::Vec3d down = floor_down(floor);
  const cv::Vec3d forward = cv::normalize(cv::Vec3d(0.0, 0.0, 1.0) - down[2] * down);
  const cv::Vec3d lateral = down.cross(forward);
  const auto h = static_cast<float>(floor.camera_height_m);
  const auto min_h = static_cast<float>(params_.min_height_m);
  const auto max_h = static_cast<float>(params_.max_height_m);
  const auto max_r = static_cast<float>(params_.max_range_m);
  const auto depth_k = static_cast<float>(geometry_.fx_px * geometry_.baseline_m * 16.0);
  const auto area_k = static_cast<float>(1.0 / (geometry_.fx_px * geometry_.fx_px));
  const float tan_min = column_tan_edges_.front();
  const float tan_max = column_tan_edges_.back();
  const auto inv_ring = static_cast<float>(1.0 / kRingM);

  const cv::Rect area = roi & cv::Rect(cv::Point(0, 0), disparity16.size());
  for (int v = area.y; v < area.y + area.height; ++v) {
    const double y = (v - geometry_.cy_px) / geometry_.fy_px;
    const auto n_x = static_cast<float>(down[0]);
    const auto f_x = static_cast<float>(forward[0]);
    const auto l_x = static_cast<float>(lateral[0]);
    const auto n_row = static_cast<float>(down[1] * y + down[2]);
    const auto f_row = static_cast<float>(forward[1] * y + forward[2]);
    const auto l_row = static_cast<float>(lateral[1] * y + lateral[2]);
    const auto* row = disparity16.ptr<std::int16_t>(v);
    for (int u = area.x; u < area.x + area.width; ++u) {
      const int d16 = row[u];
      if (d16 < min_valid_disparity16 || d16 <= 0) {
        continue;
      }
      const float z = depth_k / static_cast<float>(d16);
      const float x = column_x_[static_cast<std::size_t>(u)];
      const float height = h - z * (n_x * x + n_row);
      if (height < min_h || height > max_h) {
        continue;
      }
      const float ahead = z * (f_x * x + f_row);
      if (ahead <= 0.0F) {
        continue;
      }
      const float side = z * (l_x * x + l_row);
      const float tan_bearing = side / ahead;
      if (tan_bearing < tan_min || tan_bearing >= tan_max) {
        continue;
      }
      const float range = std::sqrt(ahead * ahead + side * side);
      if (range >= max_r) {
        continue;
      }
      const auto column =
          static_cast<int>(std::upper_bound(column_tan_edges_.begin() + 1,
                                            column_tan_edges_.end() - 1, tan_bearing) -
                           (column_tan_edges_.begin() + 1));
      const int ring = std::min(rings_ - 1, static_cast<int>(range * inv_ring));
      Cell& cell = cells_[static_cast<std::size_t>(ring * columns_ + column)];
      ++cell.points;
      cell.range_sum_m += range;
      cell.tan_bearing_sum += tan_bearing;
      cell.area_m2 += z * z * area_k;
      cell.max_height_m = std::max(cell.max_height_m, height);
    }
  }
  cluster(report);
  return report;
}

void ObstacleDetector::cluster(ObstacleReport& report) {
  std::fill(label_.begin(), label_.end(), -1);
  // A cell holding an eighth of the smallest obstacle's surface is occupied: stray
  // matches spread thin over many cells, a surface fills its cells (a face in a 5 cm ring
  // holds its height times the column's width, 1.5 degrees of range: a 10 cm face 0.0026 r
  // m^2, an eighth of the default min_area_m2 from half a metre on).
  const double cell_area = params_.min_area_m2 / 8.0;
  const auto occupied = [&](int index) {
    return static_cast<double>(cells_[static_cast<std::size_t>(index)].area_m2) >= cell_area;
  };
  int labels = 0;
  for (int seed = 0; seed < rings_ * columns_; ++seed) {
    if (label_[static_cast<std::size_t>(seed)] >= 0 || !occupied(seed)) {
      continue;
    }
    // Flood fill over the 8 neighbours: one object's surface spreads over neighbouring
    // rings (depth noise) and columns.
    stack_.clear();
    stack_.push_back(seed);
    label_[static_cast<std::size_t>(seed)] = labels;
    double area = 0.0;
    float max_height = 0.0F;
    while (!stack_.empty()) {
      const int index = stack_.back();
      stack_.pop_back();
      const Cell& cell = cells_[static_cast<std::size_t>(index)];
      area += static_cast<double>(cell.area_m2);
      max_height = std::max(max_height, cell.max_height_m);
      const int ring = index / columns_, column = index % columns_;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int r = ring + dr, c = column + dc;
          if (r < 0 || r >= rings_ || c < 0 || c >= columns_) {
            continue;
          }
          const int neighbour = r * columns_ + c;
          if (label_[static_cast<std::size_t>(neighbour)] < 0 && occupied(neighbour)) {
            label_[static_cast<std::size_t>(neighbour)] = labels;
            stack_.push_back(neighbour);
          }
        }
      }
    }
    cluster_area_[static_cast<std::size_t>(labels)] = area;
    cluster_height_[static_cast<std::size_t>(labels)] = max_height;
    ++labels;
    if (area >= params_.min_area_m2) {
      ++report.clusters;
      report.area_m2 += area;
    }
  }

  // Each sector's nearest obstacle: walking out ring by ring, the ring in which the
  // obstacles' surface in that sector first adds up to a quarter of the smallest one's
  // (5 cm x 5 cm by default). A few stray matches in front of a face do not move it; the
  // face's own ring does. Its distance is that ring's mean range there.
  const double near_area = params_.min_area_m2 / 4.0;
  std::array<double, ObstacleReport::kMaxSectors> reached{};
  for (int ring = 0; ring < rings_; ++ring) {
    for (int s = 0; s < report.sectors; ++s) {
      ObstacleSector& sector = report.sector[static_cast<std::size_t>(s)];
      if (sector.distance_m >= 0.0) {
        continue;
      }
      double range_sum = 0.0, tan_sum = 0.0, points = 0.0, area = 0.0;
      float height = 0.0F;
      for (int c = s * kColumnsPerSector; c < (s + 1) * kColumnsPerSector; ++c) {
        const auto index = static_cast<std::size_t>(ring * columns_ + c);
        const int label = label_[index];
        if (label < 0 || cluster_area_[static_cast<std::size_t>(label)] < params_.min_area_m2) {
          continue;
        }
        const Cell& cell = cells_[index];
        range_sum += static_cast<double>(cell.range_sum_m);
        tan_sum += static_cast<double>(cell.tan_bearing_sum);
        points += cell.points;
        area += static_cast<double>(cell.area_m2);
        height = std::max(height, cluster_height_[static_cast<std::size_t>(label)]);
      }
      double& total = reached[static_cast<std::size_t>(s)];
      total += area;
      if (points > 0.0 && total >= near_area) {
        sector.distance_m = range_sum / points;
        sector.bearing_deg = std::atan(tan_sum / points) * kDegreesPerRadian;
        sector.height_m = static_cast<double>(height);
      }
    }
  }
  for (int s = 0; s < report.sectors; ++s) {
    const double d = report.sector[static_cast<std::size_t>(s)].distance_m;
    if (d >= 0.0 && (report.nearest < 0 ||
                     d < report.sector[static_cast<std::size_t>(report.nearest)].distance_m)) {
      report.nearest = s;
    }
  }
}

}  // namespace stepguard
