#include "gantryd/engine/scan_budget.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "base/checksum.h"
#include "base/error.h"
#include "brdf/analytic/generator.h"
#include "brdf/direction_source.h"
#include "brdf/evaluation.h"
#include "brdf/merl_grid.h"
#include "brdf/named_sets.h"
#include "brdf/reconstruction.h"
#include "gantry/reachability.h"
#include "gantryd/engine/measurement.h"
#include "gantryd/engine/plot.h"
#include "gantryd/engine/scan_plan.h"
#include "gantryd/engine/scanner.h"
#include "gantry/motion.h"

namespace gantry::daemon {

BudgetFixedTimes budget_fixed_times(const GantryModel& g) {
  BudgetFixedTimes f;
  f.warmup_s = g.config.light.warmup_s;
  f.dark_frames_s = dark_frames_time_s(g.config);
  for (const auto& a : g.config.axes)
    f.homing_max_s = std::max(f.homing_max_s, homing_time_s(a, a.max - a.min));
  f.calibration_s = white_tile_time_s(*g.planner, g.config, g.kinematics->home());
  return f;
}

std::string budget_cache_stem(const std::string& model_checksum, const std::string& config_hash,
                              const std::optional<std::filesystem::path>& lab_folder) {
  std::string stem = "budget-" + model_checksum + "-" + config_hash;
  if (lab_folder) {
    std::string names;
    for (const auto& f : material_files(*lab_folder)) names.append(f.stem().string()).append("\n");
    stem += "-lab-" + brdf::hex64(brdf::checksum64(names.data(), names.size())).substr(0, 12);
  }
  return stem;
}

std::string fixed_times_text(const BudgetFixedTimes& f) {
  char t[320];
  std::snprintf(t, sizeof t,
                "lamp warm-up %.0f s once per switch-on, dark frames %.0f s once per service start, homing at most %.0f s once per "
                "power-up, white-tile calibration %.0f s when the last is too old",
                f.warmup_s, f.dark_frames_s, f.homing_max_s, f.calibration_s);
  return t;
}

Budget compute_budget(const GantryModel& g, const brdf::Model& model, const BudgetOptions& o) {
  Budget b;
  b.options = o;
  b.model_checksum = model.checksum_hex();
  b.config_hash = g.config.hash;
  b.fixed = budget_fixed_times(g);
  const std::vector<std::uint8_t> mask = reachable_mask(*g.planner, o.cancelled);
  std::vector<std::shared_ptr<const brdf::Material>> mats;
  std::vector<const brdf::Material*> ptrs;
  if (!o.lab.empty()) {
    for (const auto& m : o.lab) mats.push_back(m.material);
  } else {
    for (int i = 0; i < o.materials; ++i)
      mats.push_back(std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(kBudgetFirstMaterial + i, 1)));
  }
  for (const auto& m : mats) ptrs.push_back(m.get());
  const auto tests = brdf::prepare_test_materials(model, ptrs);
  for (int n = 1; n <= o.n_max; ++n) {
    brdf::throw_if_cancelled(o.cancelled, "the budget");
    brdf::DirectionRequest req;
    req.set = brdf::set_name(brdf::NamedSet::optimized);
    req.seed = o.seed;
    req.restarts = o.restarts;
    req.mask = &mask;
    req.cancelled = o.cancelled;
    const ScanPlan sp = plan_scan_cached(g, model, o.plans, req, n);
    const Plan& plan = sp.plan;
    BudgetRow row;
    row.n = n;
    row.planned_time_s = plan.planned_time_s;
    row.condition_number = sp.condition_number;
    row.unreachable = static_cast<int>(plan.unreachable.size());
    double sum = 0, sum2 = 0;
    b.per_material.assign(mats.size(), 0.0);
    for (std::size_t m = 0; m < mats.size(); ++m) {
      std::vector<brdf::Sample> samples;
      for (const auto& p : plan.poses) samples.push_back({p.direction, mats[m]->eval(p.direction), std::nullopt});
      if (samples.empty()) continue;
      brdf::ReconstructionOptions o;
      o.covariance = false;
      const brdf::Reconstruction rec = brdf::reconstruct(model, samples, o);
      const double e = brdf::mapped_rmse(model, tests[m], rec.coefficients()).mean();
      sum += e;
      sum2 += e * e;
      b.per_material[m] = e;
      row.worst_mapped_rmse = std::max(row.worst_mapped_rmse, e);
    }
    const double count = static_cast<double>(mats.size());
    row.expected_mapped_rmse = sum / count;
    if (mats.size() > 1) {
      const double var = std::max(0.0, (sum2 - sum * sum / count) / (count - 1));
      row.expected_mapped_rmse_se = std::sqrt(var / count);
    }
    b.rows.push_back(row);
    if (o.on_row) o.on_row(row);
  }
  return b;
}

nlohmann::json to_json(const Budget& b) {
  const nlohmann::json fixed = {{"warmup_s", b.fixed.warmup_s}, {"dark_frames_s", b.fixed.dark_frames_s},
                                {"homing_max_s", b.fixed.homing_max_s}, {"calibration_s", b.fixed.calibration_s}};
  nlohmann::json materials = {{"first", "analytic:" + std::to_string(kBudgetFirstMaterial)}, {"count", b.options.materials}};
  if (!b.options.lab.empty()) {
    nlohmann::json names = nlohmann::json::array();
    for (const auto& m : b.options.lab) names.push_back(m.name);
    materials = {{"folder", b.options.lab_folder}, {"names", names}, {"count", names.size()}};
  }
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : b.rows)
    rows.push_back({{"n", r.n}, {"planned_time_s", r.planned_time_s}, {"expected_mapped_rmse", r.expected_mapped_rmse},
                    {"expected_mapped_rmse_se", r.expected_mapped_rmse_se}, {"worst_mapped_rmse", r.worst_mapped_rmse}, {"condition_number", r.condition_number}, {"unreachable", r.unreachable}});
  return {{"rows", rows},
          {"model_checksum", b.model_checksum},
          {"config_hash", b.config_hash},
          {"fixed_time_s", b.fixed.warmup_s},  // the field before fixed_times
          {"fixed_times", fixed},
          {"materials", materials},
          {"restarts", b.options.restarts},
          {"seed", b.options.seed}};
}

std::string budget_table_head() {
  return "| n | planned scan time | expected mapped RMSE (+- standard error) | worst | time per sample |\n|---|---|---|---|---|\n";
}

std::string budget_table_row(const BudgetRow& r) {
  char line[192];
  std::snprintf(line, sizeof line, "| %d | %d min %02d s | %.4f +- %.4f | %.4f | %.1f s |\n", r.n, static_cast<int>(r.planned_time_s) / 60,
                static_cast<int>(r.planned_time_s) % 60, r.expected_mapped_rmse, r.expected_mapped_rmse_se, r.worst_mapped_rmse,
                r.planned_time_s / r.n);
  return line;
}

std::string budget_table(const Budget& b) {
  std::string t = budget_table_head();
  for (const auto& r : b.rows) t += budget_table_row(r);
  return t;
}

bool budget_plot(const Budget& b, const std::filesystem::path& png, std::string* why) {
  std::string dat = "# n planned_time_min expected_rmse worst_rmse\n";
  for (const auto& r : b.rows) {
    char line[96];
    std::snprintf(line, sizeof line, "%d %.4f %.6f %.6f\n", r.n, r.planned_time_s / 60, r.expected_mapped_rmse, r.worst_mapped_rmse);
    dat += line;
  }
  PlotFiles f;
  f.data.push_back({"budget.dat", dat});
  f.script =
      "set title 'Scan time against expected error'\n"
      "set xlabel 'samples n'\nset ylabel 'expected mapped RMSE'\nset y2label 'planned scan time [min]'\n"
      "set ytics nomirror\nset y2tics\nset grid\nset key top center\n"
      "plot 'budget.dat' using 1:3 with linespoints lw 2 title 'expected error (mean)', "
      "'' using 1:4 with lines dt 2 title 'worst material', "
      "'' using 1:2 axes x1y2 with linespoints lw 2 title 'planned scan time'\n";
  return run_gnuplot(f, png, why);
}

}  // namespace gantry::daemon
