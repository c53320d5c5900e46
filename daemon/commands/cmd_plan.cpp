#include <cstdio>
#include <memory>
#include <numbers>

#include "base/error.h"
#include "base/output_file.h"
#include "commands.h"
#include "base/units.h"
#include "brdf/dirs_file.h"
#include "gantryd/engine/backends.h"
#include "gantryd/engine/dry_run.h"
#include "gantryd/engine/gantry_model.h"
#include "gantryd/engine/scan_plan.h"
#include "gantryd/formats/plan_json.h"

namespace gantry::daemon::cli {

Action add_plan(CLI::App& app) {
  struct Args {
    std::string config, model, set, json;
    int n = 0;
    std::uint64_t seed = 1;
    int restarts = 50;
    std::string plan_cache;
    bool no_plan_cache = false;
  };
  auto a = std::make_shared<Args>();
  app.add_option("--config", a->config, "Gantry description (JSON)")->required();
  app.add_option("--model", a->model, "Model (default: the built-in model)");
  app.add_option("--directions", a->set, "optimized | table1 | industry | random | DIRS.json")->required();
  CLI::Option* n_opt = app.add_option("-n", a->n, "Number of directions (default 20; a DIRS.json gives its own)");
  app.add_option("--seed", a->seed, "Optimiser / random seed")->capture_default_str();
  app.add_option("--restarts", a->restarts, "Optimiser restarts")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--json", a->json, "PLAN.json to write")->required();
  add_plan_cache_options(app, a->plan_cache, a->no_plan_cache);
  return [a, n_opt] {
    const auto g = GantryModel::load(a->config);
    const GantryConfig& cfg = g.config;
    validate_devices(cfg);  // the whole description, as dry-run and the service read it
    const std::string model_path = a->model.empty() ? default_model_path().string() : a->model;
    if (!std::filesystem::exists(model_path)) throw brdf::InputError("--model " + model_path + ": no such file");
    const std::optional<PlanCache> cache = plan_cache_of(a->plan_cache, a->no_plan_cache);
    const std::optional<brdf::VerifiedFiles> trusted = cache ? std::optional(cache->verified_models()) : std::nullopt;
    const brdf::Model model = brdf::Model::open(model_path, trusted ? &*trusted : nullptr);
    brdf::check_output_target(a->json, "PLAN.json");
    int n = a->n;  // given: as given (0 is refused below, not read as "not given")
    if (!n_opt->count()) n = brdf::file_direction_count(a->set);
    if (!n_opt->count() && n == 0) n = 20;
    if (n < 1 || n > 200) throw brdf::InputError("-n " + std::to_string(n) + " outside [1, 200]");
    brdf::DirectionRequest req;
    req.set = a->set;
    req.seed = a->seed;
    req.restarts = a->restarts;
    bool from_cache = false;
    const ScanPlan s = plan_scan_cached(g, model, cache ? &*cache : nullptr, req, n, nullptr, &from_cache);
    const Plan& plan = s.plan;
    brdf::write_json(a->json, s.json);
    std::printf("%s: %zu poses, %zu unreachable; planned %.1f s, table order %.1f s (%.0f %% faster)%s\n",
                cfg.name.c_str(), plan.poses.size(), plan.unreachable.size(), plan.planned_time_s,
                plan.table_order_time_s,
                plan.table_order_time_s > 0 ? 100 * (1 - plan.planned_time_s / plan.table_order_time_s) : 0.0,
                from_cache ? "; from the plan cache" : "");
    for (const auto& u : plan.unreachable)
      std::printf("  unreachable: direction %d (%.2f, %.2f, %.2f deg): %s\n", u.index, brdf::rad_to_deg(u.direction.theta_h_rad),
                  brdf::rad_to_deg(u.direction.theta_d_rad), brdf::rad_to_deg(u.direction.phi_d_rad), u.reason.c_str());
    for (const auto& u : plan.unresolved)
      std::printf("  unresolved: direction %d: %s\n", u.index, u.reason.c_str());
    return 0;
  };
}

}  // namespace gantry::daemon::cli
