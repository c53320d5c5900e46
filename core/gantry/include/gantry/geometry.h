#pragma once
// Kinematic geometries: how a gantry's joints place the light and the camera around a flat sample.
// One file per geometry in core/gantry/src/geometries/, chosen by the config key /geometry/type through
// the table in geometry_registry.cpp (docs/adding-hardware.md has the checklist for a new one).
//
// Frame: the sample's local frame, normal +z, origin at the sample centre. A direction is a unit vector
// from the sample centre towards the light or the camera (the BRDF's w_i and w_o).
// Joint values are radians for rotary joints ("elevation" joints hold the angle from the normal:
// 0 = overhead, pi/2 = grazing; a negative value swings the arm through the zenith to the other side).
#include <array>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

namespace gantry {

struct ArmDirections {
  Eigen::Vector3d light;
  Eigen::Vector3d camera;
};

constexpr int kMaxJoints = 4;
using Joints = std::array<double, kMaxJoints>;  // in the geometry's role order; unused entries 0

struct JointRole {
  const char* name;  // the config key under /geometry/axes, e.g. "light_azimuth"
  bool periodic;     // a full turn is the same pose (the planner adds turns within the soft limits)
};

class Geometry {
 public:
  virtual ~Geometry() = default;
  virtual std::string_view name() const = 0;
  virtual std::span<const JointRole> roles() const = 0;
  // Forward kinematics: the light and camera directions of joint values q (roles() order).
  virtual ArmDirections forward(const Joints& q) const = 0;
  // Inverse kinematics: every joint solution that places light and camera exactly along `a` (unit
  // vectors), periodic joints in (-pi, pi]. Empty when the geometry cannot reach this pair as given.
  virtual std::vector<Joints> inverse(const ArmDirections& a) const = 0;
  // For an isotropic sample, any rotation about the normal gives an equivalent pair. The rotations
  // [rad] worth trying for pair `a`: by default `samples` evenly spaced ones; geometries with a fixed
  // light plane return the rotations that bring the light into it.
  virtual std::vector<double> isotropic_rotations_rad(const ArmDirections& a, int samples) const;
};

// The registry: nullptr for an unknown name.
std::unique_ptr<Geometry> make_geometry(std::string_view type);
std::vector<std::string> geometry_names();

// Shared helpers of the geometries.
Eigen::Vector3d direction_from_angles(double zenith_rad, double azimuth_rad);
Eigen::Vector3d rotate_about_normal(const Eigen::Vector3d& v, double angle_rad);
double wrap_pi(double angle_rad);  // into (-pi, pi]
// Angle of a direction (any length) from the normal.
double zenith_rad(const Eigen::Vector3d& v);
// Angle between the light and camera directions (unit vectors): 2 theta_d.
double separation_rad(const ArmDirections& a);

}  // namespace gantry
