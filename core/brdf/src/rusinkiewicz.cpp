#include "brdf/rusinkiewicz.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace brdf {
namespace {

using Eigen::Vector3d;

Vector3d rotate_z(const Vector3d& v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

Vector3d rotate_y(const Vector3d& v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c * v.x() + s * v.z(), v.y(), -s * v.x() + c * v.z()};
}

constexpr double kTiny = 1e-12;

}  // namespace

LightView to_light_view(const HalfDiff& hd, double phi_h_rad) {
  const double st = std::sin(hd.theta_d_rad), ct = std::cos(hd.theta_d_rad);
  const Vector3d d(st * std::cos(hd.phi_d_rad), st * std::sin(hd.phi_d_rad), ct);
  const Vector3d h = rotate_z(Vector3d(std::sin(hd.theta_h_rad), 0.0, std::cos(hd.theta_h_rad)), phi_h_rad);
  const Vector3d wi = rotate_z(rotate_y(d, hd.theta_h_rad), phi_h_rad);
  const Vector3d wo = 2.0 * wi.dot(h) * h - wi;
  return {wi, wo};
}

HalfDiffPhiH from_light_view(const Vector3d& light, const Vector3d& view) {
  const Vector3d wi = light.normalized();
  const Vector3d wo = view.normalized();
  Vector3d h = wi + wo;
  if (h.norm() < kTiny) {
    // Opposite directions: take the normal's part orthogonal to w_i (see header).
    h = Vector3d::UnitZ() - wi.z() * wi;
    if (h.norm() < kTiny) h = Vector3d::UnitX();
  }
  h.normalize();

  HalfDiffPhiH out;
  out.hd.theta_h_rad = std::acos(std::clamp(h.z(), -1.0, 1.0));
  const double rxy = std::hypot(h.x(), h.y());
  out.phi_h_rad = rxy < kTiny ? 0.0 : std::atan2(h.y(), h.x());

  const Vector3d d = rotate_y(rotate_z(wi, -out.phi_h_rad), -out.hd.theta_h_rad);
  out.hd.theta_d_rad = std::acos(std::clamp(d.z(), -1.0, 1.0));
  const double dxy = std::hypot(d.x(), d.y());
  double pd = dxy < kTiny ? 0.0 : std::atan2(d.y(), d.x());
  if (pd < 0) pd += 2.0 * std::numbers::pi;
  out.hd.phi_d_rad = pd;
  return out;
}

double fold_phi_d(double phi_d_rad) {
  const double pi = std::numbers::pi;
  double p = std::fmod(phi_d_rad, pi);
  if (p < 0) p += pi;
  if (p >= pi) p -= pi;
  return p;
}

CosPair normal_cosines(const HalfDiff& hd) {
  const double a = std::cos(hd.theta_d_rad) * std::cos(hd.theta_h_rad);
  const double b = std::sin(hd.theta_d_rad) * std::cos(hd.phi_d_rad) * std::sin(hd.theta_h_rad);
  return {a - b, a + b};
}

}  // namespace brdf
