#pragma once
// Joint solutions shared by the geometries: an arm with an azimuth and an elevation joint, and an arm
// swinging in the xz plane.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "gantry/geometry.h"

namespace gantry::arm {

// Tolerance on the out-of-plane component for an arm confined to the xz plane.
constexpr double kPlaneTolerance = 1e-9;

struct AzEl {
  double azimuth_rad, zenith_rad;
};

// An azimuth + elevation arm pointing along unit v: (atan2(y, x), acos z), and the equivalent with the
// arm swung through the zenith, (az + pi, -zenith). At the pole the azimuth is free; 0 is returned.
inline std::vector<AzEl> azimuth_elevation(const Eigen::Vector3d& v) {
  const double zen = std::acos(std::clamp(v.z(), -1.0, 1.0));
  const double az = (std::abs(v.x()) + std::abs(v.y()) > 1e-15) ? std::atan2(v.y(), v.x()) : 0.0;
  std::vector<AzEl> s{{az, zen}};
  if (zen > 1e-12) s.push_back({wrap_pi(az + std::numbers::pi), -zen});
  return s;
}

// A signed elevation in the xz plane: v = (sin e, 0, cos e); nullopt if v leaves the plane.
inline std::optional<double> plane_elevation(const Eigen::Vector3d& v) {
  if (std::abs(v.y()) > kPlaneTolerance) return std::nullopt;
  return std::atan2(v.x(), v.z());
}

// The rotations about the normal that bring unit v into the xz plane (x >= 0 and x <= 0).
inline std::vector<double> rotations_into_plane(const Eigen::Vector3d& v) {
  const double az = (std::abs(v.x()) + std::abs(v.y()) > 1e-15) ? std::atan2(v.y(), v.x()) : 0.0;
  return {wrap_pi(-az), wrap_pi(std::numbers::pi - az)};
}

}  // namespace gantry::arm
