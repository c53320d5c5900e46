#pragma once
// A free correction of a specular lobe's shape, for the peaks and grazing rises of measured materials
// that no closed-form distribution follows (docs/model.md, "A lobe shape of its own"):
//   f_shaped = f_lobe * exp(a(u) + b(theta_d)),  u = sqrt(theta_h / 90 deg) (the MERL grid's theta_h axis),
// a and b piecewise linear between fixed knots, a = 0 at theta_h = 0 and b = 0 for theta_d up to
// 30 deg, so the lobe's colour keeps its meaning at the peak; both hold their last value beyond the
// last knot.
#include <array>

#include "base/units.h"

namespace brdf::analytic {

inline constexpr int kShapeHalfKnots = 8;  // free knots of a, after the fixed a(0) = 0
inline constexpr int kShapeDiffKnots = 5;  // free knots of b, after the fixed b(30 deg) = 0
// u of every knot of a, the fixed first one included: theta_h 0, 0.58, 1.52, 3.25, 6.6, 11.7, 20.7, 38, 90 deg.
inline constexpr std::array<double, kShapeHalfKnots + 1> kShapeHalfU = {0.0, 0.08, 0.13, 0.19, 0.27, 0.36, 0.48, 0.65, 1.0};
// theta_d of every knot of b, the fixed first one included.
inline constexpr std::array<double, kShapeDiffKnots + 1> kShapeDiffRad = {
    deg_to_rad(30.0), deg_to_rad(45.0), deg_to_rad(60.0), deg_to_rad(70.0), deg_to_rad(80.0), deg_to_rad(90.0)};
// Knot values beyond this no longer act as a shape but as switching a lobe off or on.
inline constexpr double kShapeLnBound = 5.0;

// The lobe's width may change with theta_d too: its D is that of alpha exp(w r(theta_d)) (normalised,
// at most kWidthAlphaMax or alpha itself if larger), r = 0 up to 30 deg and rising linearly to 1 at
// 90 deg. |w| <= kWidthLnBound.
inline constexpr double kWidthLnBound = 2.0;
inline constexpr double kWidthAlphaMax = 0.95;

struct LobeShape {
  std::array<double, kShapeHalfKnots> ln_half{};  // a at kShapeHalfU[1..]
  std::array<double, kShapeDiffKnots> ln_diff{};  // b at kShapeDiffRad[1..]
  double ln_width_grazing = 0.0;                  // w
};

// The angles the shape is a function of, for cos theta_h and cos theta_d of a light and view pair:
// computed once per pair, so that its lobes share them (lobes.h, LobeEvaluator).
struct LobeShapeAngles {
  double u;            // sqrt(theta_h / 90 deg)
  double theta_d_rad;
};
LobeShapeAngles lobe_shape_angles(double cos_theta_h, double cos_theta_d);
// exp(a(u) + b(theta_d)); the width does not enter it.
double shape_factor(const LobeShape& s, const LobeShapeAngles& a);
// exp(w r(theta_d)), the scale of the lobe's alpha.
double shape_alpha_scale(const LobeShape& s, const LobeShapeAngles& a);

}  // namespace brdf::analytic
