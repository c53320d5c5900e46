#pragma once
// Fresnel reflectance for unpolarised light (Born and Wolf, Principles of Optics, Sec. 1.5).
// cos_i is the cosine between the incident direction and the (micro)surface normal, in [0, 1].
#include <complex>

namespace brdf::analytic {

// Schlick 1994: F = F0 + (1 - F0)(1 - cos_i)^5.
double fresnel_schlick(double f0, double cos_i);

// Exact, for a real relative index eta = n_t / n_i; total internal reflection gives 1.
double fresnel_dielectric(double cos_i, double eta);

// Exact, for a complex relative index eta = n + i k (conductors; k = 0 reduces to the dielectric):
//   sin t = sin i / eta,  r_s = (cos i - eta cos t)/(cos i + eta cos t),  r_p = (eta cos i - cos t)/(eta cos i + cos t),
//   F = (|r_s|^2 + |r_p|^2) / 2.
double fresnel_conductor(double cos_i, std::complex<double> eta);

}  // namespace brdf::analytic
