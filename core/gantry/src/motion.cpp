#include "gantry/motion.h"

#include <algorithm>
#include <cmath>

namespace gantry {

double trapezoid_time_s(double d, double v, double a) {
  d = std::abs(d);
  if (d >= v * v / a) return d / v + v / a;
  return 2 * std::sqrt(d / a);
}

double homing_time_s(const hw::AxisSpec& axis, double distance) {
  constexpr double kHomingSpeedFraction = 0.5;
  return trapezoid_time_s(distance, axis.max_velocity * kHomingSpeedFraction, axis.acceleration);
}

double trapezoid_position(double d, double v, double a, double t) {
  const double total = trapezoid_time_s(d, v, a);
  if (t <= 0) return 0;
  if (t >= total) return d;
  const double ta = std::min(v / a, total / 2);  // acceleration phase
  const double vp = a * ta;                      // peak velocity
  if (t <= ta) return 0.5 * a * t * t;
  const double cruise = total - 2 * ta;
  if (t <= ta + cruise) return 0.5 * a * ta * ta + vp * (t - ta);
  const double td = total - t;
  return d - 0.5 * a * td * td;
}

double move_time_s(const GantryConfig& config, const AxisValues& from, const AxisValues& to) {
  double t = 0;
  bool moved = false;
  for (std::size_t i = 0; i < config.axes.size(); ++i) {
    const auto& a = config.axes[i];
    const double d = std::abs(to[i] - from[i]);
    if (d <= a.tolerance) continue;
    moved = true;
    t = std::max(t, trapezoid_time_s(d, a.max_velocity, a.acceleration));
  }
  return moved ? t + config.measurement.settle_s : 0.0;
}

}  // namespace gantry
