#include "brdf/analytic/fresnel.h"

#include <algorithm>
#include <cmath>

namespace brdf::analytic {

double fresnel_schlick(double f0, double cos_i) {
  const double m = 1.0 - std::clamp(cos_i, 0.0, 1.0);
  const double m2 = m * m;
  return f0 + (1.0 - f0) * m2 * m2 * m;
}

double fresnel_dielectric(double cos_i, double eta) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const double sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.0) return 1.0;
  const double cos_t = std::sqrt(1.0 - sin2_t);
  const double rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const double rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return 0.5 * (rs * rs + rp * rp);
}

double fresnel_conductor(double cos_i, std::complex<double> eta) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const std::complex<double> sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
  const std::complex<double> cos_t = std::sqrt(1.0 - sin2_t);
  const std::complex<double> rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const std::complex<double> rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return 0.5 * (std::norm(rs) + std::norm(rp));
}

}  // namespace brdf::analytic
