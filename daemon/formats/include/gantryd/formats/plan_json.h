#pragma once
// PLAN.json (../shared/docs/interfaces.md) and the JSON forms of directions and poses.
#include <nlohmann/json.hpp>

#include "brdf/model_file.h"
#include "gantry/pose_planner.h"

namespace gantry::daemon {

nlohmann::json direction_json(const brdf::HalfDiff& d);          // degrees, with the MERL cell
nlohmann::json axes_json(const GantryConfig& g, const AxisValues& v);  // {"name": value}
// The plan with the unreachable directions' nearest reachable substitutes and their cost in condition
// number (`mask`: reachable cells; may be empty when nothing is unreachable).
nlohmann::json plan_json(const GantryConfig& g, const Plan& plan, const brdf::Model& model,
                         const std::vector<brdf::HalfDiff>& directions, const std::vector<std::uint8_t>& mask);

}  // namespace gantry::daemon
