#include "gantry/kinematics.h"

#include <cstdio>
#include <cstdlib>
#include <numbers>

#include "base/units.h"

namespace gantry {

namespace {
}

Kinematics::Kinematics(const GantryConfig& config, std::unique_ptr<Geometry> geometry)
    : config_(&config), geometry_(geometry ? std::move(geometry) : make_geometry(config.geometry.type)) {
  if (!geometry_) {
    std::fprintf(stderr, "Kinematics: unknown geometry %s (config not validated)\n", config.geometry.type.c_str());
    std::abort();
  }
  for (const auto& role : geometry_->roles()) {
    const auto it = config.geometry.axes.find(role.name);
    const int i = it == config.geometry.axes.end() ? -1 : config.axis_index(it->second);
    if (i < 0) {
      std::fprintf(stderr, "Kinematics: role %s has no axis (config not validated)\n", role.name);
      std::abort();
    }
    joint_axes_.push_back(i);
  }
}

Joints Kinematics::joints_of(const AxisValues& axes) const {
  Joints q{};
  for (std::size_t j = 0; j < joint_axes_.size(); ++j) q[j] = axes[joint_axes_[j]] * brdf::kRadPerDeg;
  return q;
}

void Kinematics::set_joints(const Joints& q, AxisValues& axes) const {
  for (std::size_t j = 0; j < joint_axes_.size(); ++j) axes[joint_axes_[j]] = q[j] * brdf::kDegPerRad;
}

AxisValues Kinematics::home() const {
  AxisValues v;
  for (const auto& a : config_->axes) v.push_back(a.home_position);
  return v;
}

}  // namespace gantry
