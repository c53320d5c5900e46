#pragma once
// A direction set resolved on the model and planned on the gantry, with its PLAN.json.
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "brdf/direction_source.h"
#include "brdf/model_file.h"
#include "gantry/pose_planner.h"
#include "gantryd/engine/gantry_model.h"
#include "gantryd/engine/plan_cache.h"
#include "gantryd/engine/stage_timer.h"
#include "gantryd/formats/plan_cache_file.h"

namespace gantry::daemon {

// A direction set resolved on the model and planned on the gantry: the optimiser only sees the cells
// this gantry measures; the reachable mask is computed only when the optimiser or a substitute needs it.
// A request's own mask (req.mask, this gantry's) is used as given. `timer` (may be null) gets
// plan.mask, plan.directions and plan.tour.
ScanPlan plan_scan(const GantryModel& g, const brdf::Model& model, brdf::DirectionRequest req, int n,
                   StageTimer* timer = nullptr);
// Whether a request's plan may be kept: named point sets (a DIRS.json file may change between requests).
bool plan_keepable(const std::string& set);
// plan_scan through the plan cache `cache` (may be null): a keepable set's plan is read from it when
// there (`timer` gets plan.cache; *from_cache, if given, says so), else computed and stored in it.
ScanPlan plan_scan_cached(const GantryModel& g, const brdf::Model& model, const PlanCache* cache,
                          brdf::DirectionRequest req, int n, StageTimer* timer = nullptr, bool* from_cache = nullptr);

}  // namespace gantry::daemon
