#include "brdf/instrument_geometry.h"

#include <algorithm>
#include <cmath>

namespace brdf::qc {

Eigen::Vector3d colour_light(double illumination_rad) {
  return {std::sin(illumination_rad), 0.0, std::cos(illumination_rad)};
}

Eigen::Vector3d aspecular_view(double illumination_rad, double aspecular_rad) {
  // The mirror direction is at -illumination; the aspecular angle turns it towards the light.
  const double t = -illumination_rad + aspecular_rad;
  return {std::sin(t), 0.0, std::cos(t)};
}

double fresnel_unpolarised(double cos_i, double n) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const double sin_t2 = (1 - cos_i * cos_i) / (n * n);
  if (sin_t2 >= 1) return 1.0;
  const double cos_t = std::sqrt(1 - sin_t2);
  const double rs = (cos_i - n * cos_t) / (cos_i + n * cos_t);
  const double rp = (n * cos_i - cos_t) / (n * cos_i + cos_t);
  return 0.5 * (rs * rs + rp * rp);
}

Eigen::Vector3d aperture_direction(double theta_rad, double u_rad, double v_rad, double side) {
  return {side * std::sin(theta_rad + u_rad) * std::cos(v_rad), std::sin(v_rad), std::cos(theta_rad + u_rad) * std::cos(v_rad)};
}

}  // namespace brdf::qc
