#pragma once
// A direction set resolved on the model and planned on the gantry, with its PLAN.json.
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "brdf/direction_source.h"
#include "brdf/model_file.h"
#include "gantry/pose_planner.h"
#include "gantryd/engine/gantry_model.h"
#include "gantryd/engine/stage_timer.h"

namespace gantry::daemon {

// A direction set resolved on the model and planned on the gantry: the optimiser only sees the cells
// this gantry measures; the reachable mask is computed only when the optimiser or a substitute needs it.
struct ScanPlan {
  brdf::DirectionDraw draw;
  std::vector<brdf::HalfDiff> directions;  // the cells' bin-start angles, in the set's order
  Plan plan;
  std::vector<std::uint8_t> mask;          // empty if not needed
  nlohmann::json json;                     // PLAN.json, with the direction set
};
// `timer` (may be null) gets plan.mask, plan.directions and plan.tour.
ScanPlan plan_scan(const GantryModel& g, const brdf::Model& model, brdf::DirectionRequest req, int n,
                   StageTimer* timer = nullptr);

}  // namespace gantry::daemon
