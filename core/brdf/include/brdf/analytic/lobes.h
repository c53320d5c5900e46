#pragma once
// Reflectance lobes of the analytic materials. Each returns f_r [1/sr] per RGB channel for unit light
// and view vectors in the surface frame (normal +z), both above the horizon.
#include <array>
#include <complex>
#include <limits>
#include <optional>
#include <variant>

#include <Eigen/Core>

#include "brdf/analytic/lobe_shape.h"
#include "brdf/analytic/microfacet.h"
#include "brdf/material.h"

namespace brdf::analytic {

// f = albedo / pi.
struct Lambertian {
  Rgb albedo{};
};

// A diffuse base under a smooth interface that darkens it at grazing angles, Schlick's transmission
// with strength e in [0, 1] (e = 1: 1 - F of a Schlick interface, up to its constant; Ashikhmin and
// Shirley 2000 use the same shape): f = albedo / pi (1 - e (1 - cos_i)^5)(1 - e (1 - cos_o)^5).
struct EdgeDarkDiffuse {
  Rgb albedo{};
  double edge = 0.0;
};

// Oren and Nayar 1994, qualitative model: f = albedo / pi (A + B max(0, cos(phi_i - phi_o)) sin a tan b),
// A = 1 - 0.5 s^2 / (s^2 + 0.33), B = 0.45 s^2 / (s^2 + 0.09), a = max(theta_i, theta_o), b = min(...).
struct OrenNayar {
  Rgb albedo{};
  double sigma_rad = 0.3;
};

// Fresnel of a specular lobe: Schlick with F0 per channel, an exact dielectric (real index) or an
// exact conductor (complex index n + i k per channel).
struct SchlickFresnel {
  Rgb f0{};
};
struct DielectricFresnel {
  double eta = 1.5;
};
struct ConductorFresnel {
  std::array<std::complex<double>, 3> eta{};
};
using Fresnel = std::variant<SchlickFresnel, DielectricFresnel, ConductorFresnel>;

// Torrance-Sparrow microfacet lobe (Walter et al. 2007, eq. 20):
//   f = tint * D(h) G1(i) G1(o) F(i . h) / (4 cos theta_i cos theta_o).
struct MicrofacetLobe {
  Distribution distribution = Distribution::ggx;
  double alpha = 0.1;
  Fresnel fresnel = DielectricFresnel{};
  Rgb tint{1.0, 1.0, 1.0};
};

// Retro-reflection around w_o = w_i: f = albedo exp(-g^2 / (2 w^2)), g = angle between light and view.
struct Retroreflective {
  Rgb albedo{};
  double width_rad = 0.1;
};

// Cloth sheen, "Charlie" distribution (Estevez and Kulla 2017) with Neubelt and Pettineo's visibility:
//   D = (2 + 1/r) sin(theta_h)^(1/r) / (2 pi),  f = color D / (4 (cos_i + cos_o - cos_i cos_o)).
struct Sheen {
  Rgb color{};
  double roughness = 0.5;
};

// Generalised-Trowbridge-Reitz lobe (Burley 2012, "Physically-Based Shading at Disney", App. B):
//   D = (gamma - 1)(alpha^2 - 1) / (pi (1 - alpha^(2 (1 - gamma)))) / (1 + (alpha^2 - 1) cos^2 theta_h)^gamma,
//   f = tint * D G1(i) G1(o) F(i . h) / (4 (cos theta_i cos theta_o)^q), G1 GGX's with the same alpha;
// q = 1 is the microfacet model, q < 1 the weaker rise towards grazing angles that measured materials
// show (their peaks fall off near the horizon).
// gamma = 2 is GGX; gamma < 2 gives the heavier tails of measured materials (gamma -> 1 is the limit
// (alpha^2 - 1) / (2 pi ln alpha)). alpha in (0, 1), gamma > 0 (normalisable for every gamma).
// With a shape (lobe_shape.h), f is multiplied by its factor: D is then no longer normalised.
struct GtrLobe {
  double alpha = 0.1;
  double gamma = 2.0;
  Fresnel fresnel = SchlickFresnel{{0.04, 0.04, 0.04}};
  Rgb tint{1.0, 1.0, 1.0};
  double cos_power = 1.0;  // q
  // ln of D's normalisation, gtr_ln_norm(alpha, gamma); AnalyticMaterial's constructor fills it, NaN
  // means "compute it at every evaluation".
  double ln_norm = std::numeric_limits<double>::quiet_NaN();
  std::optional<LobeShape> shape;
};

using Lobe = std::variant<Lambertian, OrenNayar, MicrofacetLobe, Retroreflective, Sheen, GtrLobe, EdgeDarkDiffuse>;

Rgb eval_lobe(const Lobe& lobe, const Eigen::Vector3d& wi, const Eigen::Vector3d& wo);

// Lobes at one light and view pair: each value is eval_lobe's to the bit, but the half vector, the lobe
// shape's angles and (for a shaped lobe with the same knots as the shaped one before, as in the two-lobe
// family) its factor are computed once for all of them. wi and wo are held by reference.
class LobeEvaluator {
 public:
  LobeEvaluator(const Eigen::Vector3d& wi, const Eigen::Vector3d& wo) : wi_(wi), wo_(wo) {}
  Rgb operator()(const Lobe& lobe);
  Rgb operator()(const GtrLobe& lobe);
  Rgb operator()(const EdgeDarkDiffuse& lobe);

 private:
  struct Visitor;  // the per-lobe formulas (lobes.cpp)
  const Eigen::Vector3d& half();
  const LobeShapeAngles& shape_angles();  // of half() and clamp(wi . half(), 0, 1)
  double shape_factor_of(const LobeShape& shape);  // cached for the last knots seen

  const Eigen::Vector3d& wi_;
  const Eigen::Vector3d& wo_;
  std::optional<Eigen::Vector3d> half_;
  std::optional<LobeShapeAngles> angles_;
  std::optional<LobeShape> factor_knots_;  // the knots factor_ is of (its width not used)
  double factor_ = 0;
};
Rgb eval_fresnel(const Fresnel& f, double cos_i);
double gtr_ndf(double cos_theta_h, double alpha, double gamma);
double gtr_ln_norm(double alpha, double gamma);
// D with its normalisation given (ln_norm = gtr_ln_norm(alpha, gamma)).
double gtr_ndf(double cos_theta_h, double alpha, double gamma, double ln_norm);

}  // namespace brdf::analytic
