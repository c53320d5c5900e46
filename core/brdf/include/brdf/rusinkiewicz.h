#pragma once
// Rusinkiewicz half/difference coordinates (Rusinkiewicz 1998), MERL convention:
//   h = normalize(w_i + w_o),  d = R_y(-theta_h) R_z(-phi_h) w_i,
// with w_i the light direction, w_o the view direction, both unit vectors in the local frame of the
// surface (normal = +z). All angles are radians.
//
// Singular cases, resolved deterministically:
//   theta_h = 0: phi_h is undefined; we take phi_h = 0 (for an isotropic BRDF the value does not
//                depend on it, and phi_d is then measured from the +x axis).
//   theta_d = 0: w_i = w_o = h and phi_d is undefined; we take phi_d = 0.
//   w_i = -w_o : h is undefined (only reachable at the horizon); we take h as the normal's component
//                orthogonal to w_i (or +x if w_i is the normal itself), so theta_d = pi/2.
#include <Eigen/Core>

namespace brdf {

struct HalfDiff {
  double theta_h_rad = 0;
  double theta_d_rad = 0;
  double phi_d_rad = 0;  // [0, 2 pi) from from_light_view(); any value accepted as input
};

struct LightView {
  Eigen::Vector3d light;  // w_i
  Eigen::Vector3d view;   // w_o
};

// w_i = R_z(phi_h) R_y(theta_h) d,  d = (sin td cos pd, sin td sin pd, cos td),
// h = R_z(phi_h) (sin th, 0, cos th),  w_o = 2 (w_i . h) h - w_i.
LightView to_light_view(const HalfDiff& hd, double phi_h_rad = 0.0);

struct HalfDiffPhiH {
  HalfDiff hd;
  double phi_h_rad = 0;  // (-pi, pi]
};

// Inverse of to_light_view(). Inputs need not be normalised but must be non-zero.
HalfDiffPhiH from_light_view(const Eigen::Vector3d& light, const Eigen::Vector3d& view);

// Reciprocity: swapping light and view maps d to (-d.x, -d.y, d.z), i.e. phi_d -> phi_d + pi.
// Returns phi_d folded into [0, pi).
double fold_phi_d(double phi_d_rad);

// Cosines of the light and view with the normal, without building the vectors:
//   cos theta_i = cos td cos th - sin td cos pd sin th,  cos theta_o = cos td cos th + sin td cos pd sin th.
struct CosPair {
  double cos_light;
  double cos_view;
};
CosPair normal_cosines(const HalfDiff& hd);

}  // namespace brdf
