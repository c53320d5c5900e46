#include "brdf/analytic/microfacet.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace brdf::analytic {

double ndf(Distribution d, double cos_theta_h, double alpha) {
  if (cos_theta_h <= 0.0) return 0.0;
  const double c2 = cos_theta_h * cos_theta_h;
  const double tan2 = (1.0 - c2) / c2;
  const double a2 = alpha * alpha;
  if (d == Distribution::ggx) {
    const double t = a2 + tan2;
    return a2 / (std::numbers::pi * c2 * c2 * t * t);
  }
  return std::exp(-tan2 / a2) / (std::numbers::pi * a2 * c2 * c2);
}

double smith_g1(Distribution d, double cos_theta_v, double alpha) {
  if (cos_theta_v <= 0.0) return 0.0;
  const double c2 = std::min(cos_theta_v * cos_theta_v, 1.0);
  const double tan2 = (1.0 - c2) / c2;
  if (d == Distribution::ggx) return 2.0 / (1.0 + std::sqrt(1.0 + alpha * alpha * tan2));
  if (tan2 <= 0.0) return 1.0;
  const double a = 1.0 / (alpha * std::sqrt(tan2));
  const double lambda = 0.5 * (std::erf(a) - 1.0) + std::exp(-a * a) / (2.0 * a * std::sqrt(std::numbers::pi));
  return 1.0 / (1.0 + lambda);
}

}  // namespace brdf::analytic
