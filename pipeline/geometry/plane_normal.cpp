#include "pipeline/geometry/plane_normal.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace stepguard {

PlaneNormal plane_normal(double cff, double cfl, double cfh, double cll, double clh, double chh) {
  PlaneNormal out;
  const double off_diagonal = cfl * cfl + cfh * cfh + clh * clh;
  const double q = (cff + cll + chh) / 3.0;
  const double p2 =
      (cff - q) * (cff - q) + (cll - q) * (cll - q) + (chh - q) * (chh - q) + 2.0 * off_diagonal;
  const double p = std::sqrt(p2 / 6.0);
  double smallest = q, middle = q;
  if (p > 1e-15) {
    // B = (A - qI) / p; det(B) / 2 = cos(3 phi).
    const double bff = (cff - q) / p, bll = (cll - q) / p, bhh = (chh - q) / p;
    const double bfl = cfl / p, bfh = cfh / p, blh = clh / p;
    const double det = bff * (bll * bhh - blh * blh) - bfl * (bfl * bhh - blh * bfh) +
                       bfh * (bfl * blh - bll * bfh);
    const double phi = std::acos(std::clamp(det / 2.0, -1.0, 1.0)) / 3.0;
    const double largest = q + 2.0 * p * std::cos(phi);
    smallest = q + 2.0 * p * std::cos(phi + 2.0 * std::numbers::pi / 3.0);
    middle = 3.0 * q - largest - smallest;
  }
  out.off_plane_var = std::max(0.0, smallest);
  out.middle_var = std::max(0.0, middle);
  // The eigenvector: the largest cross product of two rows of (A - smallest I).
  const double r0[3] = {cff - smallest, cfl, cfh};
  const double r1[3] = {cfl, cll - smallest, clh};
  const double r2[3] = {cfh, clh, chh - smallest};
  const auto cross = [](const double* a, const double* b, double* c) {
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
    return c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
  };
  double c01[3], c02[3], c12[3];
  const double n01 = cross(r0, r1, c01), n02 = cross(r0, r2, c02), n12 = cross(r1, r2, c12);
  const double* best = c01;
  double best_norm = n01;
  if (n02 > best_norm) {
    best = c02, best_norm = n02;
  }
  if (n12 > best_norm) {
    best = c12, best_norm = n12;
  }
  // Isotropic, or a repeated smallest eigenvalue (points on a line): no normal to speak
  // of, and the cross products are rounding (n stays up; middle_var tells a line).
  const double scale = cff + cll + chh;
  if (!(best_norm > 1e-12 * scale * scale * scale * scale)) {
    return out;
  }
  const double s = (best[2] < 0.0 ? -1.0 : 1.0) / std::sqrt(best_norm);
  out.n_f = best[0] * s;
  out.n_l = best[1] * s;
  out.n_h = best[2] * s;
  return out;
}

}  // namespace stepguard
