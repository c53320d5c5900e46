#include "gantry/constraints.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "base/units.h"
#include "gantry/camera_model.h"
#include "gantry/motion.h"

namespace gantry {
namespace {

constexpr double kStepRad = 0.05 * brdf::kRadPerDeg;  // resolution of the footprint zenith limits

std::string deg(double rad) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f deg", rad * brdf::kDegPerRad);
  return b;
}

// The lit cone (apex at the source, axis towards the sample centre, half-angle beta) holds the ROI.
bool light_covers_roi(const GantryConfig& g, double zenith_rad) {
  const Eigen::Vector3d dir = direction_from_angles(zenith_rad, 0);
  const Eigen::Vector3d src = dir * g.light.distance_mm;
  const double cos_beta = std::cos(g.light.beam_half_angle_rad);
  for (int k = 0; k < 32; ++k) {
    const double a = 2 * std::numbers::pi * k / 32;
    const Eigen::Vector3d p(g.sample.roi_radius_mm * std::cos(a), g.sample.roi_radius_mm * std::sin(a), 0);
    if ((p - src).normalized().dot(-dir) < cos_beta) return false;
  }
  return true;
}

bool camera_sees_roi(const GantryConfig& g, double zenith_rad) {
  const CameraPose p = camera_pose(g.camera, direction_from_angles(zenith_rad, 0));
  return roi_inside_sensor(g.camera, g.sample, p) &&
         roi_pixel_count(g.camera, g.sample, zenith_rad) >= g.camera.min_roi_pixels;
}

template <class Ok>
double zenith_limit(double max_rad, Ok&& ok) {
  double z = 0;
  while (z + kStepRad <= max_rad && ok(z + kStepRad)) z += kStepRad;
  return z + kStepRad > max_rad && ok(max_rad) ? max_rad : z;
}

}  // namespace

Constraints::Constraints(const Kinematics& k) : k_(&k) {
  const GantryConfig& g = k.config();
  if (!light_covers_roi(g, 0))
    throw ConfigError(g.file + ": /light/beam_half_angle_deg = " + std::to_string(g.light.beam_half_angle_rad * brdf::kDegPerRad) +
                      ": the lit cone does not hold the region of interest (radius " +
                      std::to_string(g.sample.roi_radius_mm) + " mm) even at normal incidence");
  if (!camera_sees_roi(g, 0))
    throw ConfigError(g.file + ": /camera/min_roi_pixels = " + std::to_string(g.camera.min_roi_pixels) +
                      ": the region of interest images with " +
                      std::to_string(static_cast<long>(roi_pixel_count(g.camera, g.sample, 0))) +
                      " pixels at normal view (or leaves the sensor)");
  light_limit_rad_ = zenith_limit(g.constraints.max_zenith_rad, [&](double z) { return light_covers_roi(g, z); });
  min_theta_h_rad_ = g.constraints.min_theta_h_rad.value_or(angular_resolution_rad(g));
  camera_limit_rad_ = zenith_limit(g.constraints.max_zenith_rad, [&](double z) { return camera_sees_roi(g, z); });
}

double Constraints::angular_resolution_rad(const GantryConfig& g) {
  const double aperture_mm = g.camera.focal_length_mm / (2 * g.camera.f_number);
  const double r = g.sample.roi_radius_mm;
  return 0.5 * (std::atan((g.light.source_radius_mm + r) / g.light.distance_mm) +
                std::atan((aperture_mm + r) / g.camera.distance_mm));
}

Check Constraints::check_directions(const ArmDirections& a) const {
  const double zl = zenith_rad(a.light), zc = zenith_rad(a.camera);
  if (zl > light_limit_rad_ + 1e-12)
    return {false, "light zenith " + deg(zl) + " beyond the limit " + deg(light_limit_rad_)};
  if (zc > camera_limit_rad_ + 1e-12)
    return {false, "camera zenith " + deg(zc) + " beyond the limit " + deg(camera_limit_rad_)};
  const double sep = separation_rad(a);
  if (sep < k_->config().constraints.min_separation_rad - 1e-12)
    return {false, "light-camera separation " + deg(sep) + " below the minimum " +
                       deg(k_->config().constraints.min_separation_rad)};
  return {};
}

Check Constraints::check_resolution(const brdf::HalfDiff& d) const {
  if (d.theta_h_rad < min_theta_h_rad_ - 1e-12)
    return {false, "theta_h " + deg(d.theta_h_rad) + " below the angular resolution " + deg(min_theta_h_rad_) +
                       " (the sample averages over the specular peak)"};
  return {};
}

Check Constraints::check_zones(const ArmDirections& a, double margin) const {
  for (const auto& z : k_->config().constraints.forbidden) {
    const Eigen::Vector3d& v = z.arm == "light" ? a.light : a.camera;
    const double zen = zenith_rad(v);
    if (zen < z.zenith_min_rad - margin || zen > z.zenith_max_rad + margin) continue;
    double az = std::atan2(v.y(), v.x());
    const double lo = z.azimuth_min_rad - margin;
    az = lo + std::fmod(std::fmod(az - lo, 2 * std::numbers::pi) + 2 * std::numbers::pi, 2 * std::numbers::pi);
    if (az <= z.azimuth_max_rad + margin)
      return {false, z.arm + " in forbidden zone \"" + z.reason + "\" (azimuth " + deg(std::atan2(v.y(), v.x())) +
                         ", zenith " + deg(zen) + ")"};
  }
  return {};
}

Check Constraints::check_full_circle_zones(const ArmDirections& a) const {
  for (const auto& z : k_->config().constraints.forbidden) {
    if (z.azimuth_max_rad - z.azimuth_min_rad < 2 * std::numbers::pi) continue;
    const double zen = zenith_rad(z.arm == "light" ? a.light : a.camera);
    if (zen >= z.zenith_min_rad && zen <= z.zenith_max_rad)
      return {false, z.arm + " in forbidden zone \"" + z.reason + "\" at every azimuth (zenith " + deg(zen) + ")"};
  }
  return {};
}

Check Constraints::check_limits(const AxisValues& axes) const {
  const auto& cfg = k_->config();
  for (std::size_t i = 0; i < cfg.axes.size(); ++i) {
    const auto& a = cfg.axes[i];
    if (!std::isfinite(axes[i]) || axes[i] < a.min - 1e-9 || axes[i] > a.max + 1e-9) {
      char b[200];
      std::snprintf(b, sizeof b, "axis %s target %.4f %s outside its soft limits [%g, %g]", a.name.c_str(), axes[i],
                    a.unit(), a.min, a.max);
      return {false, b};
    }
  }
  return {};
}

Check Constraints::check_path(const AxisValues& from, const AxisValues& to, int samples, double margin) const {
  const auto& cfg = k_->config();
  double total = 0;
  for (std::size_t i = 0; i < cfg.axes.size(); ++i)
    total = std::max(total, trapezoid_time_s(to[i] - from[i], cfg.axes[i].max_velocity, cfg.axes[i].acceleration));
  if (total <= 0) return {};
  const double min_sep = cfg.constraints.min_separation_rad + margin;
  AxisValues p = from;
  for (int k = 1; k < samples; ++k) {
    const double t = total * k / samples;
    for (std::size_t i = 0; i < cfg.axes.size(); ++i) {
      const double d = to[i] - from[i];
      p[i] = from[i] + std::copysign(trapezoid_position(std::abs(d), cfg.axes[i].max_velocity, cfg.axes[i].acceleration, t), d);
    }
    const ArmDirections a = k_->forward(p);
    const double sep = separation_rad(a);
    auto at = [&] {
      char text[48];
      std::snprintf(text, sizeof text, " at %.0f %% of the move", 100.0 * k / samples);
      return std::string(text);
    };
    if (sep < min_sep - 1e-12)
      return {false, "path: light-camera separation " + deg(sep) + " below the minimum " + deg(min_sep) + at()};
    if (auto z = check_zones(a, margin); !z) return {false, "path: " + z.reason + at()};
  }
  return {};
}

Check Constraints::check_axes(const AxisValues& axes) const {
  if (auto c = check_limits(axes); !c) return c;
  const ArmDirections a = k_->forward(axes);
  if (auto c = check_directions(a); !c) return c;
  return check_zones(a);
}

}  // namespace gantry
