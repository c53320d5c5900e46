#pragma once
// The two-lobe family the built-in database draws from, and that tools/fit_priors fits to measured
// materials at development time: a diffuse base darkened at grazing angles plus two GTR lobes under
// one shared shape correction and a width of each that may change with theta_d (lobe_shape.h),
//   f = rho_d / pi (1 - e x_i)(1 - e x_o)
//       + exp(a(u) + b(theta_d)) sum_j s_j * D_j(h) G1(i) G1(o) S_j(i . h) / (4 (cos_i cos_o)^q_j),
//   D_j = D_gtr(h; alpha_j exp(w_j r(theta_d)), gamma_j), normalised for that width (lobe_shape.h),
//   S_j(c) = 1 + (g_j - 1)(1 - c)^5,  x = (1 - cos)^5,
// where s_j is the lobe's colour at normal incidence and g_j its gain at grazing incidence: Schlick's
// Fresnel with f0 = 1 / g_j, times g_j (lobes.h; g_j < 1, f0 > 1, lets a lobe fall off at grazing
// angles as many measured materials do, which a Fresnel term alone cannot).
// Parameters are unconstrained reals z (so that Gaussian priors and least squares apply):
//   z[0..2]        ln rho_d per channel
//   z[3+6j..5+6j]  ln s_j per channel
//   z[6+6j]        ln g_j
//   z[7+6j]        alpha_j = kAlphaMin + (kAlphaMax - kAlphaMin) logistic(z)
//   z[8+6j]        gamma_j = 1 + kGammaMinusOneMin + (kGammaMinusOneMax - kGammaMinusOneMin) logistic(z)
//   z[15]          e = logistic(z)
//   z[16+j]        q_j = logistic(z)
//   z[18..25]      a at the knots kShapeHalfU[1..8], in [-kShapeLnBound, kShapeLnBound]
//   z[26..30]      b at the knots kShapeDiffRad[1..5], likewise
//   z[31+j]        w_j, lobe j's width change towards grazing theta_d, in [-kWidthLnBound, kWidthLnBound]
// (smooth bounds, so that a fit never sits on a clamp with a zero gradient); colours and gains are
// clamped to the ranges below.
#include <array>
#include <string>

#include "brdf/analytic/lobe_shape.h"
#include "brdf/analytic/material.h"

namespace brdf::analytic {

inline constexpr int kWidthParams = 2;  // one w_j per lobe
inline constexpr int kTwoLobeParams = 18 + kShapeHalfKnots + kShapeDiffKnots + kWidthParams;
using TwoLobeParams = std::array<double, kTwoLobeParams>;

// Where each parameter sits in z (the layout above); code that reads or writes one parameter of
// TwoLobeParams goes through these, c a colour channel in 0..2, j a lobe in 0..1.
namespace two_lobe_z {
constexpr int diffuse(int c) { return c; }
constexpr int lobe_colour(int j, int c) { return 3 + 6 * j + c; }
constexpr int lobe_gain(int j) { return 6 + 6 * j; }
constexpr int lobe_alpha(int j) { return 7 + 6 * j; }
constexpr int lobe_gamma(int j) { return 8 + 6 * j; }
constexpr int edge() { return 15; }
constexpr int cos_power(int j) { return 16 + j; }
constexpr int shape_half(int k) { return 18 + k; }                    // k in 0..kShapeHalfKnots-1
constexpr int shape_diff(int k) { return 18 + kShapeHalfKnots + k; }  // k in 0..kShapeDiffKnots-1
constexpr int width_grazing(int j) { return 18 + kShapeHalfKnots + kShapeDiffKnots + j; }
}  // namespace two_lobe_z

inline constexpr double kAlphaMax = 0.95;
inline constexpr double kAlphaMin = 5e-4;
inline constexpr double kGammaMinusOneMin = -0.8;
inline constexpr double kGammaMinusOneMax = 60.0;
inline constexpr double kGainMin = 1e-3;
inline constexpr double kGainMax = 1e6;
inline constexpr double kLnColourMin = -14.0;  // rho_d, s_j >= 8e-7
inline constexpr double kLnColourMax = 6.0;    // s_j <= 400 (a sharp lobe's peak colour is not bounded by 1)
// Logits beyond +-kLogitBound leave a parameter within 3.4e-4 of its bound: f no longer changes there.
inline constexpr double kLogitBound = 8.0;

// The box of z in which every parameter still changes f: colours and gains within their clamps, logits
// within +-kLogitBound, shape knots within +-kShapeLnBound. Beyond it f is flat in that parameter, so a
// fit must stay inside (a free fit drifts out to arbitrary values that would enter the families'
// covariances).
struct ParamRange {
  double lo, hi;
};
ParamRange two_lobe_param_range(int k);

struct TwoLobe {
  Rgb diffuse{};               // rho_d
  double edge = 0.0;           // e
  std::array<GtrLobe, 2> lobe; // tint = s_j g_j, Schlick f0 = 1 / g_j, both with the family's shape
};

TwoLobe two_lobe_from_params(const TwoLobeParams& z);
// The same material with its lobes listed sharper first (lobe 0 has the smaller alpha), every per-lobe
// parameter moved with its lobe: so that fits, and the families fitted to them, compare like with like.
TwoLobeParams sharper_lobe_first(const TwoLobeParams& z);
// f of the family for unit light and view vectors above the horizon (what two_lobe_material evaluates).
Rgb eval_two_lobe(const TwoLobe& t, const Eigen::Vector3d& wi, const Eigen::Vector3d& wo);
AnalyticMaterial two_lobe_material(std::string name, const TwoLobeParams& z);

}  // namespace brdf::analytic
