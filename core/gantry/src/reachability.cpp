#include "gantry/reachability.h"

#include <atomic>
#include <cmath>
#include <numbers>

#include "base/error.h"
#include "base/units.h"
#include "brdf/merl_grid.h"

namespace gantry {

std::vector<std::uint8_t> reachable_mask(const PosePlanner& planner, const std::function<bool()>& cancelled) {
  std::vector<std::uint8_t> mask(brdf::merl::kCells, 0);
  std::atomic<bool> stop{false};
#pragma omp parallel for schedule(dynamic, 4096)
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(brdf::merl::kCells); ++i) {
    if (stop || (i % 4096 == 0 && cancelled && cancelled())) {
      stop = true;
      continue;
    }
    const auto cell = brdf::merl::cell_of(static_cast<std::uint32_t>(i));
    if (!brdf::merl::horizon_valid(cell)) continue;
    mask[i] = planner.measurable(brdf::merl::cell_angles(cell)) ? 1 : 0;
  }
  if (stop) throw brdf::Cancelled("the reachable cells: cancelled");
  return mask;
}

std::optional<std::uint32_t> nearest_reachable_cell(const std::vector<std::uint8_t>& mask, const brdf::HalfDiff& d) {
  auto coords = [&](const brdf::HalfDiff& h) {
    const double pd = std::fmod(std::fmod(h.phi_d_rad, std::numbers::pi) + std::numbers::pi, std::numbers::pi);
    return std::array<double, 4>{h.theta_h_rad * brdf::kDegPerRad, h.theta_d_rad * brdf::kDegPerRad, std::sin(h.theta_d_rad), pd * brdf::kDegPerRad};
  };
  const auto c0 = coords(d);
  std::optional<std::uint32_t> best;
  double best_d = 1e300;
  for (std::uint32_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    const auto c = coords(brdf::merl::cell_angles(brdf::merl::cell_of(i)));
    double dp = std::abs(c[3] - c0[3]);
    dp = std::min(dp, 180.0 - dp) * 0.5 * (c[2] + c0[2]);
    const double dist = (c[0] - c0[0]) * (c[0] - c0[0]) + (c[1] - c0[1]) * (c[1] - c0[1]) + dp * dp;
    if (dist < best_d) {
      best_d = dist;
      best = i;
    }
  }
  return best;
}

}  // namespace gantry
