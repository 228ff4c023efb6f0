#pragma once

namespace stepguard {

// A plane through a cell's points by total least squares (staircase-detection-modelling-
// rgbd.txt: section 4 takes normals by PCA over each point's neighbours, section 5.2 the
// eigenvectors of a covariance; here the cell is the neighbourhood): the unit eigenvector of the
// smallest eigenvalue of the 3x3 covariance is the normal, that eigenvalue the points'
// variance off the plane, and the middle one tells points on a line (a riser seen edge on)
// from a patch. Unlike a fit of height over the ground (h = a f + b l + e), it holds for a
// vertical patch too, a wall or a riser, whose height is no function of its ground position.
struct PlaneNormal {
  double n_f = 0.0, n_l = 0.0, n_h = 1.0;  // unit normal, n_h >= 0
  double off_plane_var = 0.0;              // smallest eigenvalue, m^2
  double middle_var = 0.0;                 // middle eigenvalue, m^2
};

// The covariance's entries over forward f, lateral l and height h (symmetric): closed-form
// eigenvalues (the trigonometric solution of the characteristic cubic), no iteration and
// no allocation, at a few hundred flops a cell.
PlaneNormal plane_normal(double cff, double cfl, double cfh, double cll, double clh, double chh);

}  // namespace stepguard
