#pragma once
// Move time under a trapezoidal velocity profile per axis (acceleration a up to v_max, cruise,
// symmetric deceleration); the axes of a move start together and the move ends when the slowest axis
// is in position, plus the settle time if anything moved.
//   t(d) = d / v + v / a          if d >= v^2 / a  (reaches v_max)
//   t(d) = 2 sqrt(d / a)          otherwise        (triangular profile)
#include "gantry/kinematics.h"

namespace gantry {

double trapezoid_time_s(double distance, double max_velocity, double acceleration);
// Position along the profile at time t (for the simulated axis), from 0 to distance.
double trapezoid_position(double distance, double max_velocity, double acceleration, double t_s);

// Time of homing over `distance` of an axis: the switch is sought at half its maximum velocity (as the
// simulated axes do, sim_axis.cpp); the daemon's homing timeouts and estimates are made from it.
double homing_time_s(const hw::AxisSpec& axis, double distance);

// Time of a move between two sets of axis values; axes within their tolerance do not move.
double move_time_s(const GantryConfig& config, const AxisValues& from, const AxisValues& to);

}  // namespace gantry
