#pragma once
// Reflectance lobes of the analytic materials. Each returns f_r [1/sr] per RGB channel for unit light
// and view vectors in the surface frame (normal +z), both above the horizon.
#include <array>
#include <complex>
#include <variant>

#include <Eigen/Core>

#include "brdf/analytic/microfacet.h"
#include "brdf/material.h"

namespace brdf::analytic {

// f = albedo / pi.
struct Lambertian {
  Rgb albedo{};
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

using Lobe = std::variant<Lambertian, OrenNayar, MicrofacetLobe, Retroreflective, Sheen>;

Rgb eval_lobe(const Lobe& lobe, const Eigen::Vector3d& wi, const Eigen::Vector3d& wo);
Rgb eval_fresnel(const Fresnel& f, double cos_i);

}  // namespace brdf::analytic
