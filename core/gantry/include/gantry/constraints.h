#pragma once
// What the gantry may do (Klipper's check_move): elevation limits towards grazing, the minimum angle
// between light and camera (the camera shadows the light and the arms collide near retro-reflection),
// azimuth cable wrap (the axes' soft limits), forbidden zones, and the footprints: the lit cone must
// contain the whole region of interest, which must image inside the sensor with at least
// camera.min_roi_pixels pixels (the latter binds at grazing view), and the angular resolution: a sample
// averages over the light's and the camera's angular extent as seen from the ROI, so the half vector
// spreads by about
//   delta_h = 1/2 (atan((r_source + r_roi) / d_light) + atan((r_aperture + r_roi) / d_camera)),
// r_aperture = f / (2 N). Directions with theta_h below delta_h average over the specular peak: they
// are still reachable, but not measurable faithfully, so the reachable mask for the optimiser leaves
// them out and plans flag them (/constraints/min_theta_h_deg overrides the bound).
#include <string>

#include "brdf/rusinkiewicz.h"
#include "gantry/kinematics.h"

namespace gantry {

struct Check {
  bool ok = true;
  std::string reason;  // what is violated, with the value and the bound
  explicit operator bool() const { return ok; }
};

class Constraints {
 public:
  explicit Constraints(const Kinematics& k);

  // Checks that depend only on the arm directions (zenith, footprints, separation).
  Check check_directions(const ArmDirections& a) const;
  // The full check before a move: soft limits of every axis, then FK and the direction checks, then
  // forbidden zones.
  Check check_axes(const AxisValues& axes) const;
  // The angular-resolution bound on theta_h (not a reachability condition).
  Check check_resolution(const brdf::HalfDiff& d) const;
  // The move from `from` to `to` with every axis on its own trapezoidal profile, all starting
  // together: the arms must keep the minimum separation and stay out of the forbidden zones at
  // `samples` evenly spaced instants (the endpoints are check_axes' business), with `margin_rad` to
  // spare (the planner keeps a margin; the controller checks the bound itself).
  Check check_path(const AxisValues& from, const AxisValues& to, int samples = 16, double margin_rad = 0) const;
  // Soft limits only.
  Check check_limits(const AxisValues& axes) const;
  // Forbidden zones only, for arm directions (rotation about the normal moves the arms in azimuth).
  Check check_zones(const ArmDirections& a, double margin_rad = 0) const;
  // The zones that span every azimuth, which no rotation about the normal escapes.
  Check check_full_circle_zones(const ArmDirections& a) const;

  // Zenith limits with the footprint conditions folded in [rad].
  double light_zenith_limit_rad() const { return light_limit_rad_; }
  double camera_zenith_limit_rad() const { return camera_limit_rad_; }
  double min_theta_h_rad() const { return min_theta_h_rad_; }
  // delta_h above, from the light, camera and sample configuration.
  static double angular_resolution_rad(const GantryConfig& g);
  const Kinematics& kinematics() const { return *k_; }

 private:
  const Kinematics* k_;
  double light_limit_rad_ = 0, camera_limit_rad_ = 0, min_theta_h_rad_ = 0;
};

}  // namespace gantry
