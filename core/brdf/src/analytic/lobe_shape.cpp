#include "brdf/analytic/lobe_shape.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace brdf::analytic {
namespace {

// The piecewise-linear function through (x[0], 0), (x[k + 1], v[k]), held at v.back() beyond x.back()
// and 0 before x[0].
template <std::size_t N>
double knots_value(const std::array<double, N + 1>& x, const std::array<double, N>& v, double t) {
  if (t <= x[0]) return 0.0;
  for (std::size_t k = 0; k < N; ++k)
    if (t <= x[k + 1]) {
      const double v0 = k == 0 ? 0.0 : v[k - 1];
      return v0 + (t - x[k]) / (x[k + 1] - x[k]) * (v[k] - v0);
    }
  return v[N - 1];
}

}  // namespace

LobeShapeAngles lobe_shape_angles(double cos_theta_h, double cos_theta_d) {
  const double theta_h = std::acos(std::clamp(cos_theta_h, -1.0, 1.0));
  return {std::sqrt(theta_h / (0.5 * std::numbers::pi)), std::acos(std::clamp(cos_theta_d, -1.0, 1.0))};
}

double shape_factor(const LobeShape& s, const LobeShapeAngles& a) {
  return std::exp(knots_value(kShapeHalfU, s.ln_half, a.u) + knots_value(kShapeDiffRad, s.ln_diff, a.theta_d_rad));
}

double shape_alpha_scale(const LobeShape& s, const LobeShapeAngles& a) {
  if (s.ln_width_grazing == 0.0 || a.theta_d_rad <= kShapeDiffRad[0]) return 1.0;
  const double ramp = (a.theta_d_rad - kShapeDiffRad[0]) / (kShapeDiffRad.back() - kShapeDiffRad[0]);
  return std::exp(s.ln_width_grazing * std::min(ramp, 1.0));
}

}  // namespace brdf::analytic
