#include "gantry/camera_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "base/units.h"

namespace gantry {

namespace {
constexpr int kBoundaryPoints = 32;
}

hw::PixelFormat pixel_format_of(const CameraConfig& c) { return hw::pixel_format(c.sensor == SensorKind::bayer_rggb, c.bits); }

CameraPose camera_pose(const CameraConfig& c, const Eigen::Vector3d& dir) {
  CameraPose p;
  p.position_mm = dir.normalized() * c.distance_mm;
  p.forward = -dir.normalized();
  Eigen::Vector3d right = p.forward.cross(Eigen::Vector3d::UnitZ());
  if (right.norm() < 1e-9) right = Eigen::Vector3d::UnitY().cross(p.forward);  // looking straight down
  p.right = right.normalized();
  p.down = p.forward.cross(p.right);
  return p;
}

Eigen::Vector2d project(const CameraConfig& c, const CameraPose& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d d = x - p.position_mm;
  const double z = d.dot(p.forward);
  const double scale = c.focal_length_mm / z / (c.pixel_pitch_um * 1e-3);
  return {d.dot(p.right) * scale + c.width_px / 2.0, d.dot(p.down) * scale + c.height_px / 2.0};
}

std::optional<Eigen::Vector3d> sample_point(const CameraConfig& c, const CameraPose& p, double u, double v) {
  const double pitch_mm = c.pixel_pitch_um * 1e-3;
  const Eigen::Vector3d ray = p.forward * c.focal_length_mm + p.right * ((u - c.width_px / 2.0) * pitch_mm) +
                              p.down * ((v - c.height_px / 2.0) * pitch_mm);
  if (ray.z() >= -1e-12) return std::nullopt;
  const double t = -p.position_mm.z() / ray.z();
  return p.position_mm + t * ray;
}

template <class F>
static void for_boundary(const SampleConfig& s, F&& f) {
  for (int k = 0; k < kBoundaryPoints; ++k) {
    const double a = 2 * std::numbers::pi * k / kBoundaryPoints;
    f(Eigen::Vector3d(s.roi_radius_mm * std::cos(a), s.roi_radius_mm * std::sin(a), 0));
  }
}

Region roi_region(const CameraConfig& c, const SampleConfig& s, const CameraPose& p, int margin) {
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  for_boundary(s, [&](const Eigen::Vector3d& x) {
    const auto uv = project(c, p, x);
    u0 = std::min(u0, uv.x());
    u1 = std::max(u1, uv.x());
    v0 = std::min(v0, uv.y());
    v1 = std::max(v1, uv.y());
  });
  int x0 = std::clamp(static_cast<int>(std::floor(u0)) - margin, 0, c.width_px - 1);
  int y0 = std::clamp(static_cast<int>(std::floor(v0)) - margin, 0, c.height_px - 1);
  int x1 = std::clamp(static_cast<int>(std::ceil(u1)) + margin, x0 + 1, c.width_px);
  int y1 = std::clamp(static_cast<int>(std::ceil(v1)) + margin, y0 + 1, c.height_px);
  if (c.sensor == SensorKind::bayer_rggb) {
    x0 -= x0 % 2;
    y0 -= y0 % 2;
    x1 = std::min(x1 + (x1 - x0) % 2, c.width_px - (c.width_px % 2));
    y1 = std::min(y1 + (y1 - y0) % 2, c.height_px - (c.height_px % 2));
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

Region roi_window(const CameraConfig& c, const SampleConfig& s, int margin) {
  int x0 = c.width_px, y0 = c.height_px, x1 = 0, y1 = 0;
  for (int zenith_deg = 0; zenith_deg <= 89; zenith_deg += 1)
    for (int azimuth_deg = 0; azimuth_deg < 360; azimuth_deg += zenith_deg == 0 ? 360 : 5) {
      const double t = brdf::deg_to_rad(zenith_deg), a = brdf::deg_to_rad(azimuth_deg);
      const Region r = roi_region(c, s, camera_pose(c, {std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t)}), margin);
      x0 = std::min(x0, r.x);
      y0 = std::min(y0, r.y);
      x1 = std::max(x1, r.x + r.width);
      y1 = std::max(y1, r.y + r.height);
    }
  return {x0, y0, x1 - x0, y1 - y0};
}

bool roi_inside_sensor(const CameraConfig& c, const SampleConfig& s, const CameraPose& p) {
  bool inside = true;
  for_boundary(s, [&](const Eigen::Vector3d& x) {
    const auto uv = project(c, p, x);
    inside = inside && uv.x() >= 0 && uv.y() >= 0 && uv.x() <= c.width_px && uv.y() <= c.height_px;
  });
  return inside;
}

double roi_pixel_count(const CameraConfig& c, const SampleConfig& s, double view_zenith_rad) {
  const double footprint_mm = c.pixel_pitch_um * 1e-3 * c.distance_mm / c.focal_length_mm;
  return std::numbers::pi * s.roi_radius_mm * s.roi_radius_mm * std::cos(view_zenith_rad) / (footprint_mm * footprint_mm);
}

}  // namespace gantry
