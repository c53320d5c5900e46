#pragma once
// Microfacet distributions with Smith shadowing (Walter et al. 2007, "Microfacet Models for Refraction
// through Rough Surfaces", eq. 25-27 for GGX, eq. 33 and Heitz 2014 for Beckmann). alpha is the roughness
// (slope RMS / sqrt 2 for Beckmann), cos_theta measured from the macro normal.
namespace brdf::analytic {

enum class Distribution { ggx, beckmann };

// D(h), normalised so that the projected microfacet area integrates to one: int D cos dw = 1.
//   GGX:      D = alpha^2 / (pi cos^4 (alpha^2 + tan^2)^2)
//   Beckmann: D = exp(-tan^2 / alpha^2) / (pi alpha^2 cos^4)
double ndf(Distribution d, double cos_theta_h, double alpha);

// Smith masking G1(v) for an isotropic distribution:
//   GGX:      2 / (1 + sqrt(1 + alpha^2 tan^2))
//   Beckmann: 1 / (1 + Lambda(a)), a = 1 / (alpha tan), Lambda = (erf(a) - 1) / 2 + exp(-a^2) / (2 a sqrt(pi))
double smith_g1(Distribution d, double cos_theta_v, double alpha);

}  // namespace brdf::analytic
