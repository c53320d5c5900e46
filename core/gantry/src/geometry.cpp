#include "gantry/geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gantry {

std::vector<double> Geometry::isotropic_rotations_rad(const ArmDirections&, int samples) const {
  std::vector<double> r;
  for (int k = 0; k < samples; ++k) r.push_back(2 * std::numbers::pi * k / samples);
  return r;
}

Eigen::Vector3d direction_from_angles(double zenith_rad, double azimuth_rad) {
  const double s = std::sin(zenith_rad);
  return {s * std::cos(azimuth_rad), s * std::sin(azimuth_rad), std::cos(zenith_rad)};
}

Eigen::Vector3d rotate_about_normal(const Eigen::Vector3d& v, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

double zenith_rad(const Eigen::Vector3d& v) { return std::acos(std::clamp(v.normalized().z(), -1.0, 1.0)); }

double separation_rad(const ArmDirections& a) { return std::acos(std::clamp(a.light.dot(a.camera), -1.0, 1.0)); }

double wrap_pi(double a) {
  a = std::remainder(a, 2 * std::numbers::pi);  // [-pi, pi]
  return a <= -std::numbers::pi ? a + 2 * std::numbers::pi : a;
}

}  // namespace gantry
