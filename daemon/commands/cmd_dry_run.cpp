#include <cstdio>
#include <memory>

#include "base/error.h"
#include "base/input_file.h"
#include "commands.h"
#include "gantryd/engine/dry_run.h"

namespace gantry::daemon::cli {

namespace {

struct DryRunArgs {
  gantry::daemon::DryRunOptions o;
  std::string model, pipeline = "best";
  std::uint64_t sim_seed = 0;
  bool no_render = false;
  std::string qc_reference, qc_tolerances;
  int qc_min_samples = 3, qc_confirm = 2;
  bool no_early_stop = false;
  std::string plan_cache;
  bool no_plan_cache = false;
};

// The run's options from the flags; InputError naming the flag.
DryRunOptions dry_run_options(const DryRunArgs& a) {
  auto o = a.o;
  o.model = a.model.empty() ? gantry::daemon::default_model_path() : std::filesystem::path(a.model);
  if (a.sim_seed) o.request.sim_seed = a.sim_seed;
  if (a.pipeline != "paper" && a.pipeline != "best")
    throw brdf::InputError("--reconstruction \"" + a.pipeline + "\": not paper or best");
  o.request.reconstruction = a.pipeline == "paper" ? brdf::Pipeline::paper : brdf::Pipeline::best;
  o.request.render = !a.no_render;
  o.plan_cache = plan_cache_folder(a.plan_cache, a.no_plan_cache);
  if (a.qc_reference.empty() && (!a.qc_tolerances.empty() || a.no_early_stop))
    throw brdf::InputError("--qc-tolerances and --no-early-stop need --qc-reference");
  if (!a.qc_reference.empty()) {
    QcRequest q;
    q.reference = a.qc_reference;
    q.early_stop = !a.no_early_stop;
    q.min_samples = a.qc_min_samples;
    q.confirm = a.qc_confirm;
    if (!a.qc_tolerances.empty()) {
      try {
        q.tolerances = tolerances_from_json(brdf::read_json_input(a.qc_tolerances, "QC tolerances"));
      } catch (const RequestError& e) {
        throw brdf::InputError(a.qc_tolerances + ": " + e.what());
      }
    }
    o.request.qc = q;
  }
  return o;
}

void print_summary(const DryRunResult& r, const std::filesystem::path& out) {
  const auto& t = r.report["times"];
  const auto& img = r.report["truth"]["image"];
  std::printf("%s on %s: %zu samples, mapped RMSE %.4f (noise-free samples %.4f), rendering off by %.2f levels "
              "on average, %d at most (%d for the truth's projection onto the model); scan %.1f s (moves %.1f s, exposures %.1f s) -> %s\n",
              r.report["material"]["name"].get<std::string>().c_str(), r.report["config"]["name"].get<std::string>().c_str(),
              r.report["samples"].size(), r.mapped_rmse, r.mapped_rmse_noise_free, img["mean_levels"].get<double>(),
              img["max_levels"].get<int>(), img["floor"]["max_levels"].get<int>(), t["total_s"].get<double>(), t["move_s"].get<double>(),
              t["exposure_s"].get<double>(), out.c_str());
  for (const auto& x : r.report["outliers"]["rejected"])
    std::printf("  sample %d left out of the reconstruction: it disagrees with the others (robust |z| %.1f)\n",
                x["index"].get<int>(), x["score"].get<double>());
  for (const auto& x : r.report["outliers"]["remeasured"])
    std::printf("  sample %d measured once more: its first value disagreed with the others\n", x.get<int>());
  if (r.report.contains("reading")) std::printf("  %s\n", r.report["reading"]["text"].get<std::string>().c_str());
}

// The QC verdict's line and exit code: 0 pass, 3 fail, 4 could not decide.
int print_qc(const nlohmann::json& q) {
  std::string undecided;
  for (const auto& c : q["criteria"])
    if (c["state"] != "pass" && !c["tolerance"].is_null())
      undecided += " " + c["name"].get<std::string>() + " " + c["state"].get<std::string>();
  std::printf("QC %s after %d of %d samples%s%s%s\n", q["verdict"].get<std::string>().c_str(), q["samples_used"].get<int>(),
              q["samples_planned"].get<int>(), q["stopped_early"].get<bool>() ? " (stopped early)" : "",
              undecided.empty() ? "" : ":", undecided.c_str());
  if (q.contains("advice")) std::printf("  what would decide it: %s\n", q["advice"].get<std::string>().c_str());
  if (q.contains("reports")) std::printf("  report for the customer: qc-report.html, qc-report.csv\n");
  const std::string v = q["verdict"].get<std::string>();
  return v == "pass" ? 0 : v == "fail" ? 3 : 4;
}

int run_dry_run(const DryRunArgs& a) {
  const DryRunOptions o = dry_run_options(a);
  const auto r = gantry::daemon::dry_run(o);
  if (!r.complete) {
    std::fprintf(stderr, "gantryd dry-run: scan failed: %s (measured samples kept in %s/journal.jsonl and samples.json)\n",
                 r.report.value("error", std::string("?")).c_str(), o.out.c_str());
    return 1;
  }
  print_summary(r, o.out);
  return o.request.qc ? print_qc(r.report["qc"]) : 0;
}

}  // namespace

Action add_dry_run(CLI::App& app) {
  auto a = std::make_shared<DryRunArgs>();
  app.add_option("--config", a->o.config, "Gantry description (JSON); every backend must be \"sim\"")->required();
  app.add_option("--model", a->model, "Model (default: the built-in model)");
  app.add_option("--samples", a->o.request.samples, "Number of samples")->capture_default_str()->check(CLI::Range(1, 200));
  app.add_option("--material", a->o.request.material,
                 "Ground truth on the simulated sample: MERL .binary, NBRDF .json, analytic:INDEX[:SEED] or "
                 "sample:NAME (default: sample:orange-lacquer, a reference sample not drawn from the built-in database)");
  app.add_option("--out", a->o.out, "Output folder")->required();
  app.add_option("--directions", a->o.request.directions, "optimized | table1 | industry | random | DIRS.json")->capture_default_str();
  app.add_option("--seed", a->o.request.seed, "Direction optimiser seed")->capture_default_str();
  app.add_option("--restarts", a->o.request.restarts, "Optimiser restarts")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--sim-seed", a->sim_seed, "Simulation noise seed (default: /simulation/seed)");
  app.add_option("--reconstruction", a->pipeline, "paper | best")->capture_default_str();
  app.add_flag("--no-render", a->no_render, "Skip the sphere renderings");
  add_plan_cache_options(app, a->plan_cache, a->no_plan_cache);
  app.add_option("--qc-reference", a->qc_reference,
                 "A QC job: the golden reference, a scan folder (its samples.json) or a material as --material; "
                 "exit 0 pass, 3 fail, 4 could not decide (docs/qc.md)");
  app.add_option("--qc-tolerances", a->qc_tolerances, "QC tolerances JSON file (docs/qc.md)");
  app.add_option("--qc-min-samples", a->qc_min_samples, "QC: no verdict from fewer samples")->capture_default_str()->check(CLI::Range(1, 200));
  app.add_option("--qc-confirm", a->qc_confirm, "QC: looks in a row with the same verdict before an early stop")
      ->capture_default_str()->check(CLI::Range(1, 10));
  app.add_flag("--no-early-stop", a->no_early_stop, "QC: measure every planned sample");
  return [a] { return run_dry_run(*a); };
}

}  // namespace gantry::daemon::cli
