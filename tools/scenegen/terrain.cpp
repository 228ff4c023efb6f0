#include "tools/scenegen/terrain.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

namespace stepguard::scenegen {

namespace {

constexpr double kParallel = 1e-12;  // |ds/dt| below which a ray runs along the lines

// A ray's progress through one line's steps.
struct Cursor {
  std::size_t line;
  std::ptrdiff_t next;  // the next step to cross
  std::ptrdiff_t inc;   // +1 along +s, -1 along -s
  std::ptrdiff_t end;   // one past the last step to cross
  double inv_ds;        // dt/ds along the ray
  double t;             // where it crosses the next step
};

}  // namespace

Terrain::Terrain(const std::vector<Edge>& edges) {
  if (edges.size() > kMaxEdges) {
    throw SceneError("the terrain has more than " + std::to_string(kMaxEdges) + " edges");
  }
  for (const Edge& edge : edges) {
    const double yaw = edge.yaw_deg * std::numbers::pi / 180.0;
    Line line;
    line.nx = std::sin(yaw);
    line.nz = std::cos(yaw);
    line.z0 = edge.z_m;
    line.steps = edge_profile(edge);
    lines_.push_back(std::move(line));
  }
}

double Terrain::height_at(double x, double z) const {
  double h = 0.0;
  for (const Line& line : lines_) {
    const double s = s_of(line, x, z);
    for (const ProfileStep& step : line.steps) {
      if (s > step.s_m) {
        h += step.dh_m;
      }
    }
  }
  return h;
}

Terrain::Origin Terrain::origin(const Vec3& point) const {
  Origin o;
  o.point = point;
  o.s.reserve(lines_.size());
  o.behind.reserve(lines_.size());
  for (const Line& line : lines_) {
    const double s = s_of(line, point.x, point.z);
    std::size_t behind = 0;
    while (behind < line.steps.size() && line.steps[behind].s_m < s) {
      o.height += line.steps[behind].dh_m;
      ++behind;
    }
    o.s.push_back(s);
    o.behind.push_back(behind);
  }
  return o;
}

Hit Terrain::cast_from(const Origin& origin, const Vec3& dir, double max_t) const {
  // Each line's crossings come in order along the ray: forwards through the steps ahead
  // when the ray runs along +s, backwards through the steps behind (undoing them) when it
  // runs along -s. Merging the lines' sequences gives the intervals of constant floor
  // height in order of t; in each, the ray meets the flat floor or, at its end, the riser.
  std::array<Cursor, kMaxEdges> cursors;
  std::size_t active = 0;
  for (std::size_t li = 0; li < lines_.size(); ++li) {
    const Line& line = lines_[li];
    const double ds = line.nx * dir.x + line.nz * dir.z;
    const auto behind = static_cast<std::ptrdiff_t>(origin.behind[li]);
    const auto size = static_cast<std::ptrdiff_t>(line.steps.size());
    Cursor c{li, 0, 1, size, 1.0 / ds, 0.0};
    if (ds > kParallel && behind < size) {
      c.next = behind;
    } else if (ds < -kParallel && behind > 0) {
      c.next = behind - 1;
      c.inc = -1;
      c.end = -1;
    } else {
      continue;
    }
    c.t = (line.steps[static_cast<std::size_t>(c.next)].s_m - origin.s[li]) * c.inv_ds;
    cursors[active++] = c;
  }

  Hit hit;
  const Vec3& o = origin.point;
  double h = origin.height;
  if (o.y < h) {
    return hit;
  }
  const bool down = dir.y < 0.0;
  const double inv_down = down ? -1.0 / dir.y : 0.0;
  for (;;) {
    // The line crossed first, and where the first crossing of any other line is: up to
    // there this line's steps are walked alone, with everything in registers.
    std::size_t first = active;
    double t_first = max_t;
    double t_other = max_t;
    for (std::size_t i = 0; i < active; ++i) {
      const double t = cursors[i].t;
      if (t < t_first) {
        t_other = t_first;
        t_first = t;
        first = i;
      } else if (t < t_other) {
        t_other = t;
      }
    }
    if (first == active) {
      // The last interval: flat to max_t.
      if (down && (o.y - h) * inv_down <= max_t) {
        const double t_floor = (o.y - h) * inv_down;
        hit.surface = Surface::kTread;
        hit.t = t_floor;
        hit.point = {o.x + t_floor * dir.x, h, o.z + t_floor * dir.z};
      }
      return hit;
    }
    Cursor& c = cursors[first];
    const Line& line = lines_[c.line];
    const ProfileStep* steps = line.steps.data();
    const double s0 = origin.s[c.line];
    const double sign = static_cast<double>(c.inc);  // crossing backwards undoes a step
    std::ptrdiff_t next = c.next;
    double t = t_first;
    for (;;) {
      // Within [previous crossing, t] the floor is flat at h.
      if (down) {
        const double t_floor = (o.y - h) * inv_down;
        if (t_floor <= t) {
          hit.surface = Surface::kTread;
          hit.t = t_floor;
          hit.point = {o.x + t_floor * dir.x, h, o.z + t_floor * dir.z};
          return hit;
        }
      }
      // At the line the floor steps to h_next; a ray below the new level meets the riser.
      const double h_next = h + sign * steps[next].dh_m;
      const double y = o.y + t * dir.y;
      if (y < h_next) {
        hit.surface = Surface::kRiser;
        hit.t = t;
        hit.point = {o.x + t * dir.x, y, o.z + t * dir.z};
        hit.riser_u = line.nz * hit.point.x - line.nx * (hit.point.z - line.z0);
        return hit;
      }
      h = h_next;
      next += c.inc;
      if (next == c.end) {
        cursors[first] = cursors[--active];  // no crossings left on this line
        break;
      }
      t = (steps[next].s_m - s0) * c.inv_ds;
      if (t >= t_other) {
        c.next = next;
        c.t = t;
        break;
      }
    }
  }
}

std::optional<double> Terrain::nearest_drop_ahead(double x, double z, double half_width_m) const {
  std::optional<double> best;
  for (const Line& line : lines_) {
    const double s_foot = s_of(line, x, z);
    const double slope = std::abs(line.nx / line.nz);  // forward shift per metre sideways
    for (const ProfileStep& step : line.steps) {
      if (step.dh_m >= 0.0 || step.s_m < s_foot) {
        continue;  // a rise, or a line the foot point has crossed already
      }
      // Forward distance to the line at lateral offset dx is (s - s_foot - dx nx) / nz;
      // it is linear in dx, so its minimum over |dx| <= w is at one end (clamped at 0,
      // where the line crosses the rollator's span).
      const double ahead = (step.s_m - s_foot) / line.nz;
      const double d = std::max(0.0, ahead - half_width_m * slope);
      if (!best || d < *best) {
        best = d;
      }
    }
  }
  return best;
}

}  // namespace stepguard::scenegen
