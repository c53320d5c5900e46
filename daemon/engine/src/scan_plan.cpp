#include "gantryd/engine/scan_plan.h"

#include <algorithm>

#include <spdlog/spdlog.h>

#include "brdf/named_sets.h"
#include "gantry/reachability.h"
#include "gantryd/formats/plan_json.h"

namespace gantry::daemon {

ScanPlan plan_scan(const GantryModel& g, const brdf::Model& model, brdf::DirectionRequest req, int n, StageTimer* timer) {
  ScanPlan s;
  std::vector<std::uint8_t> own_mask;  // when the request brings none
  const auto compute_mask = [&](std::function<bool()> cancelled) {
    own_mask = reachable_mask(*g.planner, std::move(cancelled));
    req.mask = &own_mask;
  };
  if (const brdf::NamedSetInfo* set = brdf::named_set(req.set); set && set->set == brdf::NamedSet::optimized && !req.mask) {
    const auto t = timed(timer, "plan.mask");
    compute_mask(req.cancelled);
  }
  {
    const auto t = timed(timer, "plan.directions");
    brdf::DirectionDraw draw = brdf::resolve_directions(model, req, n).front();
    s.cells = std::move(draw.cells);
    s.condition_number = draw.condition_number;
  }
  for (const auto& c : s.cells) s.directions.push_back(brdf::merl::cell_angles(c));
  {
    const auto t = timed(timer, "plan.tour");
    s.plan = g.planner->plan(s.directions, g.kinematics->home());
  }
  if (!s.plan.unreachable.empty() && !req.mask) {
    const auto t = timed(timer, "plan.mask");  // for the unreachable directions' substitutes
    compute_mask({});
  }
  static const std::vector<std::uint8_t> none;
  const std::vector<std::uint8_t>& mask = req.mask ? *req.mask : none;
  if (!mask.empty()) s.reachable_cells = std::count(mask.begin(), mask.end(), 1);
  s.json = plan_json(g.config, s.plan, model, s.directions, mask);
  s.json["directions"] = {{"set", req.set}, {"n", n}, {"condition_number", s.condition_number}};
  return s;
}

bool plan_keepable(const std::string& set) {
  const brdf::NamedSetInfo* info = brdf::named_set(set);
  return info && info->point;
}

ScanPlan plan_scan_cached(const GantryModel& g, const brdf::Model& model, const PlanCache* cache,
                          brdf::DirectionRequest req, int n, StageTimer* timer, bool* from_cache) {
  if (from_cache) *from_cache = false;
  if (!cache || !plan_keepable(req.set) || program_identity().empty()) return plan_scan(g, model, std::move(req), n, timer);
  const PlanCacheKey key{program_identity(), model.checksum_hex(), g.config.hash, req.set, n, req.seed, req.restarts};
  {
    const auto t = timed(timer, "plan.cache");
    if (auto hit = cache->load(key, g.config)) {
      spdlog::info("plan of {} x {} from the plan cache ({})", req.set, n, cache->file_of(key).string());
      if (from_cache) *from_cache = true;
      return std::move(*hit);
    }
  }
  ScanPlan s = plan_scan(g, model, std::move(req), n, timer);
  cache->store(key, s);
  return s;
}

}  // namespace gantry::daemon
