#pragma once
// A geometry bound to the configured axes: converts between axis values (config order, degrees or
// millimetres as each axis says) and the geometry's joints (radians), and runs FK on axis values.
#include <memory>
#include <vector>

#include "gantry/config.h"
#include "gantry/geometry.h"

namespace gantry {

using AxisValues = std::vector<double>;  // one per configured axis, in /axes order, axis units

class Kinematics {
 public:
  // Uses the geometry named by the config unless `geometry` is given (e.g. a deliberately miswired
  // one in a test).
  explicit Kinematics(const GantryConfig& config, std::unique_ptr<Geometry> geometry = nullptr);

  const Geometry& geometry() const { return *geometry_; }
  const GantryConfig& config() const { return *config_; }
  // Axis index (in /axes) of each geometry role.
  const std::vector<int>& joint_axes() const { return joint_axes_; }

  Joints joints_of(const AxisValues& axes) const;
  // Writes the geometry's axes from joint values (radians -> degrees); other axes are left as they are.
  void set_joints(const Joints& q, AxisValues& axes) const;
  ArmDirections forward(const AxisValues& axes) const { return geometry_->forward(joints_of(axes)); }
  AxisValues home() const;  // every axis at its home position

 private:
  const GantryConfig* config_;
  std::unique_ptr<Geometry> geometry_;
  std::vector<int> joint_axes_;
};

}  // namespace gantry
