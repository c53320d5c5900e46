#include <cstdio>
#include <memory>

#include "brdf/error.h"
#include "commands.h"
#include "gantryd/dry_run.h"

namespace gantry::daemon::cli {

Action add_dry_run(CLI::App& app) {
  struct Args {
    gantry::daemon::DryRunOptions o;
    std::string model, pipeline = "best";
    std::uint64_t sim_seed = 0;
    bool no_render = false;
  };
  auto a = std::make_shared<Args>();
  app.add_option("--config", a->o.config, "Gantry description (JSON); every backend must be \"sim\"")->required();
  app.add_option("--model", a->model, "Model (default: the built-in model)");
  app.add_option("--samples", a->o.request.samples, "Number of samples")->capture_default_str()->check(CLI::Range(1, 200));
  app.add_option("--material", a->o.request.material,
                 "Ground truth on the simulated sample: MERL .binary, NBRDF .json, or analytic:INDEX[:SEED] "
                 "(default: analytic:1001, not in the built-in training set)");
  app.add_option("--out", a->o.out, "Output folder")->required();
  app.add_option("--directions", a->o.request.directions, "optimized | table1 | industry | random | DIRS.json")->capture_default_str();
  app.add_option("--seed", a->o.request.seed, "Direction optimiser seed")->capture_default_str();
  app.add_option("--restarts", a->o.request.restarts, "Optimiser restarts")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--sim-seed", a->sim_seed, "Simulation noise seed (default: /simulation/seed)");
  app.add_option("--reconstruction", a->pipeline, "paper | best")->capture_default_str();
  app.add_flag("--no-render", a->no_render, "Skip the sphere renderings");
  return [a] {
    auto o = a->o;
    o.model = a->model.empty() ? gantry::daemon::default_model_path() : std::filesystem::path(a->model);
    if (a->sim_seed) o.request.sim_seed = a->sim_seed;
    if (a->pipeline != "paper" && a->pipeline != "best")
      throw brdf::InputError("--reconstruction \"" + a->pipeline + "\": not paper or best");
    o.request.reconstruction = a->pipeline == "paper" ? brdf::Pipeline::paper : brdf::Pipeline::best;
    o.request.render = !a->no_render;
    const auto r = gantry::daemon::dry_run(o);
    if (!r.complete) {
      std::fprintf(stderr, "gantryd dry-run: scan failed: %s (measured samples kept in %s/journal.jsonl and samples.json)\n",
                   r.report.value("error", std::string("?")).c_str(), o.out.c_str());
      return 1;
    }
    const auto& t = r.report["times"];
    std::printf("%s on %s: %zu samples, mapped RMSE %.4f (noise-free samples %.4f); scan %.1f s "
                "(moves %.1f s, exposures %.1f s) -> %s\n",
                r.report["material"]["name"].get<std::string>().c_str(), r.report["config"]["name"].get<std::string>().c_str(),
                r.report["samples"].size(), r.mapped_rmse, r.mapped_rmse_noise_free, t["total_s"].get<double>(),
                t["move_s"].get<double>(), t["exposure_s"].get<double>(), o.out.c_str());
    return 0;
  };
}

}  // namespace gantry::daemon::cli
