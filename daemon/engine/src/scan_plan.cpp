#include "gantryd/engine/scan_plan.h"

#include "brdf/named_sets.h"
#include "gantry/reachability.h"
#include "gantryd/formats/plan_json.h"

namespace gantry::daemon {

ScanPlan plan_scan(const GantryModel& g, const brdf::Model& model, brdf::DirectionRequest req, int n, StageTimer* timer) {
  ScanPlan s;
  if (const brdf::NamedSetInfo* set = brdf::named_set(req.set); set && set->set == brdf::NamedSet::optimized) {
    const auto t = timed(timer, "plan.mask");
    s.mask = reachable_mask(*g.planner, req.cancelled);
    req.mask = &s.mask;
  }
  {
    const auto t = timed(timer, "plan.directions");
    s.draw = brdf::resolve_directions(model, req, n).front();
  }
  for (const auto& c : s.draw.cells) s.directions.push_back(brdf::merl::cell_angles(c));
  {
    const auto t = timed(timer, "plan.tour");
    s.plan = g.planner->plan(s.directions, g.kinematics->home());
  }
  if (!s.plan.unreachable.empty() && s.mask.empty()) {
    const auto t = timed(timer, "plan.mask");  // for the unreachable directions' substitutes
    s.mask = reachable_mask(*g.planner);
  }
  s.json = plan_json(g.config, s.plan, model, s.directions, s.mask);
  s.json["directions"] = {{"set", req.set}, {"n", n}, {"condition_number", s.draw.condition_number}};
  return s;
}

}  // namespace gantry::daemon
