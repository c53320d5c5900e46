// `gantryd budget`: scan time against expected error for n = 1..N (scan_budget.h), as a table, JSON
// and a PNG plot; `--check` measures whole simulated scans at a few n beside the expectation.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/output_file.h"
#include "base/input_file.h"
#include "brdf/dirs_file.h"
#include "commands.h"
#include "gantryd/engine/dry_run.h"
#include "gantryd/engine/scan_budget.h"
#include "gantryd/engine/scan_job.h"
#include "gantryd/engine/truth_material.h"

namespace gantry::daemon::cli {

namespace {

struct BudgetArgs {
  std::string config, model, json, png, check, plan_cache, lab_materials, data;
  bool no_plan_cache = false;
  BudgetOptions o;
  int check_materials = 4;
};

// --check "5,10,20": whole numbers in [1, n_max].
std::vector<int> parse_check(const std::string& text, int n_max) {
  std::vector<int> check;
  std::stringstream ss(text);
  for (std::string t; std::getline(ss, t, ',');) {
    char* end = nullptr;
    const long n = std::strtol(t.c_str(), &end, 10);
    if (t.empty() || *end || n < 1 || n > n_max)
      throw brdf::InputError("--check \"" + t + "\": not a whole number in [1, --n-max " + std::to_string(n_max) + "]");
    check.push_back(static_cast<int>(n));
  }
  return check;
}

// One row of the check: whole simulated scans of the first materials at n beside the expectation over
// the same materials (those whose scans completed).
nlohmann::json check_row(ScanSession& session, const BudgetArgs& a, const std::vector<NamedMaterial>& lab, int n,
                         const std::filesystem::path& scratch) {
  BudgetOptions eo = a.o;
  eo.materials = a.check_materials;
  eo.lab.assign(lab.begin(), lab.begin() + std::min<std::size_t>(lab.size(), static_cast<std::size_t>(a.check_materials)));
  const int count = lab.empty() ? a.check_materials : static_cast<int>(eo.lab.size());
  eo.n_max = n;
  if (session.plan_cache()) eo.plans = &*session.plan_cache();
  const Budget e = compute_budget(session.gantry(), session.model(), eo);
  double sum = 0, time = 0, expected = 0;
  std::string failed;
  std::vector<int> completed;  // the materials whose scans completed
  for (int m = 0; m < count; ++m) {
    ScanRequest r;
    r.name = "budget check";
    r.samples = n;
    r.restarts = a.o.restarts;
    r.seed = a.o.seed;
    r.render = false;
    r.material = lab.empty() ? "analytic:" + std::to_string(kBudgetFirstMaterial + m) : eo.lab[static_cast<std::size_t>(m)].file.string();
    std::filesystem::remove_all(scratch);
    std::filesystem::create_directories(scratch);
    JobControl c;
    ScanJobOptions jo;
    jo.scan_id = "budget-check";
    jo.folder = scratch;
    const ScanReport rep = run_scan_job(session, r, c, jo);
    if (rep.status != ScanState::complete) {
      failed += " " + r.material + " (" + rep.error.value_or("?") + ")";
      continue;
    }
    completed.push_back(m);
    sum += rep.mapped_rmse.value_or(0);
    time += rep.json["plan"]["planned_time_s"].get<double>();
  }
  const int ok = static_cast<int>(completed.size());
  for (const int m : completed) expected += e.per_material.at(static_cast<std::size_t>(m)) / ok;
  const double measured = ok ? sum / ok : 0;
  std::printf("| %d | %.4f | %.4f | %.0f s | %d of %d%s%s |\n", n, expected, measured, ok ? time / ok : 0, ok, count,
              failed.empty() ? "" : "; failed:", failed.c_str());
  return {{"n", n}, {"expected_mapped_rmse", expected}, {"measured_mapped_rmse", measured}, {"scans_complete", ok},
          {"materials", count}, {"failed", failed}};
}

// A service's budget of the same model, gantry, materials and settings (DATA/cache, written by GET
// /api/v1/budget): read instead of computed. Says on standard error why one there is not used.
std::optional<Budget> cached_budget(const BudgetArgs& a, ScanSession& session, const BudgetOptions& o, const BudgetFixedTimes& fixed) {
  if (a.data.empty()) return std::nullopt;
  const auto lab = a.lab_materials.empty() ? std::nullopt : std::optional<std::filesystem::path>(a.lab_materials);
  const std::filesystem::path file = std::filesystem::path(a.data) / "cache" /
                                     (budget_cache_stem(session.model().checksum_hex(), session.gantry().config.hash, lab) + ".json");
  if (!std::filesystem::is_regular_file(std::filesystem::symlink_status(file))) {
    std::fprintf(stderr, "gantryd budget: no budget of this model, gantry%s at %s (a service computes it on GET /api/v1/budget); "
                 "computing it here\n", lab ? " and materials" : "", file.c_str());
    return std::nullopt;
  }
  BudgetTable t;
  try {
    t = budget_table_from_json(brdf::read_json_input(file, "budget cache"), file.string());
  } catch (const brdf::InputError& e) {
    std::fprintf(stderr, "gantryd budget: the cached budget is not used: %s; computing\n", e.what());
    return std::nullopt;
  }
  const int materials = o.lab.empty() ? o.materials : static_cast<int>(o.lab.size());
  if (t.settings.restarts != o.restarts || t.settings.seed != o.seed || t.settings.materials != materials ||
      static_cast<int>(t.rows.size()) < o.n_max) {
    std::fprintf(stderr, "gantryd budget: %s has restarts %d, seed %llu, %d materials, n up to %zu, not those asked for; computing\n",
                 file.c_str(), t.settings.restarts, static_cast<unsigned long long>(t.settings.seed), t.settings.materials, t.rows.size());
    return std::nullopt;
  }
  Budget b;
  b.options = o;
  b.rows.assign(t.rows.begin(), t.rows.begin() + o.n_max);
  b.model_checksum = session.model().checksum_hex();
  b.config_hash = session.gantry().config.hash;
  b.fixed = fixed;
  std::printf("(from the service's cache %s)\n", file.c_str());
  return b;
}

int run_budget(const BudgetArgs& a) {
  const std::vector<int> check = a.check.empty() ? std::vector<int>{} : parse_check(a.check, a.o.n_max);
  const std::filesystem::path model = a.model.empty() ? default_model_path() : std::filesystem::path(a.model);
  // The check's scans plan through the same cache.
  ScanSession session(a.config, model, {}, std::nullopt, plan_cache_of(a.plan_cache, a.no_plan_cache));
  for (const auto& p : {a.json, a.png})
    if (!p.empty()) brdf::check_output_target(p, "budget output");
  BudgetOptions o = a.o;
  if (session.plan_cache()) o.plans = &*session.plan_cache();
  std::string over;
  if (!a.lab_materials.empty()) {
    o.lab = open_material_sample(a.lab_materials, o.materials);
    o.lab_folder = a.lab_materials;
    over = std::to_string(o.lab.size()) + " of the materials in " + a.lab_materials + " (";
    for (std::size_t i = 0; i < o.lab.size(); ++i) over += (i ? ", " : "") + o.lab[i].name;
    over += ")";
  } else {
    over = std::to_string(o.materials) + " held-out materials (analytic:" + std::to_string(kBudgetFirstMaterial) + "..)";
  }
  const BudgetFixedTimes fixed = budget_fixed_times(session.gantry());
  // Each row as it is computed: the whole table takes about a minute.
  std::printf("%s on %s, model %s: planned scan time and expected mapped RMSE over %s.\nOn top of the poses: %s.\n\n",
              session.gantry().config.name.c_str(), a.config.c_str(), session.model().checksum_hex().c_str(), over.c_str(),
              fixed_times_text(fixed).c_str());
  std::optional<Budget> cached = cached_budget(a, session, o, fixed);
  std::fputs(budget_table_head().c_str(), stdout);
  std::fflush(stdout);
  o.on_row = [](const BudgetRow& r) {
    std::fputs(budget_table_row(r).c_str(), stdout);
    std::fflush(stdout);
  };
  if (cached)
    for (const auto& r : cached->rows) o.on_row(r);
  const Budget b = cached ? std::move(*cached) : compute_budget(session.gantry(), session.model(), o);
  nlohmann::json out = to_json(b);
  if (!check.empty()) {
    if (!session.simulated()) throw brdf::InputError("--check needs a simulated gantry");
    std::printf("\n| n | expected (same materials, noise-free) | measured dry runs | planned scan time | scans complete |\n|---|---|---|---|---|\n");
    const std::filesystem::path scratch = std::filesystem::temp_directory_path() / ("gantry-budget-" + std::to_string(::getpid()));
    nlohmann::json rows = nlohmann::json::array();
    for (const int n : check) rows.push_back(check_row(session, a, o.lab, n, scratch));
    std::filesystem::remove_all(scratch);
    out["check"] = rows;
  }
  if (!a.json.empty()) brdf::write_json(a.json, out);
  if (!a.png.empty()) {
    std::string why;
    if (!budget_plot(b, a.png, &why)) {
      std::fprintf(stderr, "gantryd budget: no plot: %s\n", why.c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace

Action add_budget(CLI::App& app) {
  auto a = std::make_shared<BudgetArgs>();
  app.add_option("--config", a->config, "Gantry description (JSON)")->required();
  app.add_option("--model", a->model, "Model (default: the built-in model)");
  app.add_option("--n-max", a->o.n_max, "Largest n")->capture_default_str()->check(CLI::Range(1, 200));
  app.add_option("--materials", a->o.materials, "Held-out analytic materials the error is averaged over")->capture_default_str()->check(CLI::Range(1, 200));
  app.add_option("--restarts", a->o.restarts, "Optimiser restarts per n")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--seed", a->o.seed, "Optimiser seed")->capture_default_str();
  app.add_option("--json", a->json, "Write the table as JSON");
  app.add_option("--png", a->png, "Write the plot (gnuplot)");
  app.add_option("--check", a->check, "Comma-separated n: simulated scans (simulated gantry) of the first materials at these n");
  app.add_option("--check-materials", a->check_materials, "Materials per checked n")->capture_default_str()->check(CLI::Range(1, 200));
  app.add_option("--lab-materials", a->lab_materials,
                 "Average over --materials of the material files in this folder (the service's --materials) instead of analytic ones")
      ->check(CLI::ExistingDirectory);
  app.add_option("--data", a->data, "A service's data folder: print its budget of the same model, gantry and materials if it has one")
      ->check(CLI::ExistingDirectory);
  add_plan_cache_options(app, a->plan_cache, a->no_plan_cache);
  return [a]() -> int { return run_budget(*a); };
}

}  // namespace gantry::daemon::cli
