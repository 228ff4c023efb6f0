#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "tools/scenegen/scene.h"

namespace stepguard::scenegen {

// A point or direction in the world frame: x right, y up, z forward (walking direction).
struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

// Which kind of face a ray met.
enum class Surface { kNone, kTread, kRiser, kBox };

// Which face of a box a ray met: its top, or a side facing along x or along z.
enum class BoxFace { kTop, kSideX, kSideZ };

// Where a ray meets the terrain. t is the ray parameter: with a direction whose component
// along the camera's optical axis is 1, it is the depth Z in the camera frame.
struct Hit {
  Surface surface = Surface::kNone;
  double t = 0.0;
  Vec3 point;
  double riser_u = 0.0;          // on a riser: the coordinate along its edge line (for texturing)
  BoxFace face = BoxFace::kTop;  // on a box
};

// The ground: a start floor at y = 0 plus the edges' piecewise-constant profiles. Rays are
// cast exactly, interval by interval between the profile lines they cross, so thin treads
// and risers are never stepped over.
class Terrain {
 public:
  static constexpr std::size_t kMaxEdges = 32;  // a ray keeps one cursor per edge on the stack

  explicit Terrain(const std::vector<Edge>& edges);

  // Floor height at (x, z); on an edge line itself, the near side's.
  double height_at(double x, double z) const;

  // The direction-independent part of casting from one point: where it lies along each
  // edge's normal, which steps are behind it and the floor height under it. A camera
  // prepares its centre once per frame and casts all its rays from it.
  struct Origin {
    Vec3 point;
    double height = 0.0;
    std::vector<double> s;            // per line
    std::vector<std::size_t> behind;  // per line: steps with s_m < s (crossed already)
  };
  Origin origin(const Vec3& point) const;

  // First intersection of origin + t * dir, t > 0, with the treads (faces up) and risers
  // (vertical faces) up to t = max_t. A ray that starts below the floor hits nothing.
  Hit cast_from(const Origin& origin, const Vec3& dir, double max_t = 1.0e4) const;
  Hit cast(const Vec3& origin, const Vec3& dir, double max_t = 1.0e4) const {
    return cast_from(this->origin(origin), dir, max_t);
  }

  // Horizontal distance from the foot point (x, z) forward to the nearest descending edge
  // line still ahead of it (not yet crossed at x itself), the minimum over lateral offsets
  // |dx| <= half_width_m (0 when the line passes through that span). std::nullopt when none.
  std::optional<double> nearest_drop_ahead(double x, double z, double half_width_m) const;

 private:
  struct Line {
    double nx = 0.0;  // unit normal in the x-z plane: s = nx * x + nz * (z - z0)
    double nz = 1.0;
    double z0 = 0.0;
    std::vector<ProfileStep> steps;  // sorted by s
  };

  double s_of(const Line& line, double x, double z) const {
    return line.nx * x + line.nz * (z - line.z0);
  }

  std::vector<Line> lines_;
};

}  // namespace stepguard::scenegen
