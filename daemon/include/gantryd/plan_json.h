#pragma once
// PLAN.json (../shared/docs/interfaces.md) and the JSON forms of directions and poses.
#include <nlohmann/json.hpp>

#include "brdf/model_file.h"
#include "brdf/direction_source.h"
#include "gantry/pose_planner.h"
#include "gantryd/gantry_model.h"

namespace gantry::daemon {

nlohmann::json direction_json(const brdf::HalfDiff& d);          // degrees, with the MERL cell
nlohmann::json axes_json(const GantryConfig& g, const AxisValues& v);  // {"name": value}
// The plan with the unreachable directions' nearest reachable substitutes and their cost in condition
// number (`mask`: reachable cells; may be empty when nothing is unreachable).
nlohmann::json plan_json(const GantryConfig& g, const Plan& plan, const brdf::Model& model,
                         const std::vector<brdf::HalfDiff>& directions, const std::vector<std::uint8_t>& mask);

// A direction set resolved on the model and planned on the gantry: the optimiser only sees the cells
// this gantry measures; the reachable mask is computed only when the optimiser or a substitute needs it.
struct ScanPlan {
  brdf::DirectionDraw draw;
  std::vector<brdf::HalfDiff> directions;  // the cells' bin-start angles, in the set's order
  Plan plan;
  std::vector<std::uint8_t> mask;          // empty if not needed
  nlohmann::json json;                     // PLAN.json, with the direction set
};
ScanPlan plan_scan(const GantryModel& g, const brdf::Model& model, brdf::DirectionRequest req, int n);

}  // namespace gantry::daemon
