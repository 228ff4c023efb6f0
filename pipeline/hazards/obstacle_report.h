#pragma once

#include <array>
#include <cstdint>

namespace stepguard {

// The nearest obstacle in one bearing sector of the field ahead.
struct ObstacleSector {
  double bearing_min_deg = 0.0;  // the sector's edges, negative left of straight ahead
  double bearing_max_deg = 0.0;
  double distance_m = -1.0;  // horizontal range of the nearest obstacle in it, -1 when none
  double bearing_deg = 0.0;  // where that obstacle's nearest part lies
  double height_m = 0.0;     // the tallest point of its cluster above the floor
};

// The obstacle part of a frame's hazard report: sectors left to right, fixed storage so a
// frame allocates nothing.
struct ObstacleReport {
  static constexpr int kMaxSectors = 8;
  int sectors = 0;  // how many of `sector` are in use (0: obstacle detection off)
  std::array<ObstacleSector, kMaxSectors> sector{};
  int nearest = -1;      // the sector holding the nearest obstacle, -1 when none
  int clusters = 0;      // clusters found (every sector)
  double area_m2 = 0.0;  // surface of all of them

  const ObstacleSector* nearest_sector() const {
    return nearest >= 0 ? &sector[static_cast<std::size_t>(nearest)] : nullptr;
  }
};

}  // namespace stepguard
