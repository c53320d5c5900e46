#include "gantryd/formats/plan_json.h"

#include <cmath>
#include <numbers>

#include "base/units.h"
#include "brdf/directions.h"
#include "brdf/merl_grid.h"
#include "gantry/reachability.h"

namespace gantry::daemon {
namespace {

double condition_of(const brdf::Model& model, const std::vector<brdf::HalfDiff>& dirs) {
  std::vector<std::int32_t> rows;
  for (const auto& d : dirs) {
    const std::int32_t r = model.row_of_cell(brdf::merl::linear_index(brdf::merl::lookup(d)));
    if (r >= 0) rows.push_back(r);
  }
  if (rows.empty()) return 0;
  return brdf::condition_number(model, rows, std::min<int>(static_cast<int>(rows.size()), model.components()));
}

}  // namespace

nlohmann::json direction_json(const brdf::HalfDiff& d) {
  const auto c = brdf::merl::lookup(d);
  return {{"theta_h_deg", d.theta_h_rad * brdf::kDegPerRad},
          {"theta_d_deg", d.theta_d_rad * brdf::kDegPerRad},
          {"phi_d_deg", d.phi_d_rad * brdf::kDegPerRad},
          {"cell", {c.theta_h, c.theta_d, c.phi_d}}};
}

nlohmann::json axes_json(const GantryConfig& g, const AxisValues& v) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < g.axes.size(); ++i) j[g.axes[i].name] = std::round(v[i] * 1e6) / 1e6;
  return j;
}

nlohmann::json plan_json(const GantryConfig& g, const Plan& plan, const brdf::Model& model,
                         const std::vector<brdf::HalfDiff>& directions, const std::vector<std::uint8_t>& mask) {
  nlohmann::json poses = nlohmann::json::array();
  for (const auto& p : plan.poses)
    poses.push_back({{"index", p.index},
                     {"direction", direction_json(p.direction)},
                     {"axes", axes_json(g, p.pose.axes)},
                     {"swapped", p.pose.swapped},
                     {"rotation_deg", p.pose.rotation_rad * brdf::kDegPerRad},
                     {"move_time_s", p.move_time_s}});
  nlohmann::json unreachable = nlohmann::json::array();
  const double kappa = condition_of(model, directions);
  for (const auto& u : plan.unreachable) {
    nlohmann::json e{{"index", u.index}, {"direction", direction_json(u.direction)}, {"reason", u.reason}};
    if (const auto cell = mask.empty() ? std::nullopt : nearest_reachable_cell(mask, u.direction)) {
      const brdf::HalfDiff sub = brdf::merl::cell_angles(brdf::merl::cell_of(*cell));
      std::vector<brdf::HalfDiff> substituted = directions;
      substituted[u.index] = sub;
      const double k2 = condition_of(model, substituted);
      e["nearest_reachable"] = direction_json(sub);
      e["condition_number"] = kappa;
      e["condition_number_substituted"] = k2;
      e["condition_number_cost"] = k2 - kappa;
    }
    unreachable.push_back(e);
  }
  nlohmann::json unresolved = nlohmann::json::array();
  for (const auto& u : plan.unresolved)
    unresolved.push_back({{"index", u.index}, {"direction", direction_json(u.direction)}, {"reason", u.reason}});
  return {{"poses", poses},
          {"unresolved", unresolved},
          {"planned_time_s", plan.planned_time_s},
          {"table_order_time_s", plan.table_order_time_s},
          {"unreachable", unreachable},
          {"config", {{"file", g.file}, {"name", g.name}, {"hash", g.hash}}},
          {"model_checksum", model.checksum_hex()}};
}

}  // namespace gantry::daemon
