#pragma once
// Run time against error, in the technician's units: for a gantry and a model, for n = 1..n_max
// samples, the planned scan time (moves, settle, exposures: Plan::planned_time_s, home to home) and the
// expected reconstruction error. The expected error is the mean mapped RMSE (reference-facts.md) of
// reconstructions from noise-free samples, at the optimised directions this gantry reaches, of
// `materials` analytic materials outside the built-in model's training set (analytic:2000.. with seed
// 1; the built-in model trains on indices 0..99). The measurement noise adds little at the default
// exposure (the dry runs' noise-free column), which `check` measures: whole simulated scans at a few n.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "brdf/model_file.h"
#include "gantryd/engine/gantry_model.h"
#include "gantryd/engine/plan_cache.h"
#include "gantryd/engine/truth_material.h"
#include "gantryd/formats/budget_table.h"

namespace gantry::daemon {

struct BudgetOptions {
  int n_max = 40;        // [1, 200]
  int materials = 12;    // [1, 200]
  int restarts = 10;     // optimiser restarts per n
  std::uint64_t seed = 1;
  std::function<bool()> cancelled;  // asked before each n and inside its planning; true ends the computation (brdf::Cancelled)
  // Plans of each n through the plan cache (plan_scan_cached), shared with dry runs and scans of the same
  // n, seed and restarts; null: planned here.
  const PlanCache* plans = nullptr;
  std::function<void(const BudgetRow&)> on_row;  // each row as soon as it is computed (progress)
  // The materials the lab scans (open_material_sample of a --materials folder) instead of the analytic
  // ones: the expectation for what this lab measures. `lab_folder` names them in the JSON.
  std::vector<NamedMaterial> lab;
  std::string lab_folder;
};

// The times a scan pays on top of its poses, not per sample [gantry s].
struct BudgetFixedTimes {
  double warmup_s = 0;       // the lamp's warm-up, once per switch-on (/light/warmup_s)
  double dark_frames_s = 0;  // once per service start (dark_frames_time_s; the lamp is off for them)
  double homing_max_s = 0;   // at most, once per power-up: the longest travel at half speed
  double calibration_s = 0;  // the white-tile calibration from home, once per /white_tile/max_age_s and switch-on
};


struct Budget {
  BudgetOptions options;
  std::vector<BudgetRow> rows;
  std::string model_checksum, config_hash;
  std::vector<double> per_material;  // the last row's error per material (the checks compare with it)
  BudgetFixedTimes fixed;
};

BudgetFixedTimes budget_fixed_times(const GantryModel& g);
// The name a service keeps its budget under in DATA/cache (with .json and .png): per model, gantry
// config and, when computed over a lab's materials, the folder's material names.
std::string budget_cache_stem(const std::string& model_checksum, const std::string& config_hash,
                              const std::optional<std::filesystem::path>& lab_folder);
// The fixed times in one line ("lamp warm-up 300 s once per switch-on, ...").
std::string fixed_times_text(const BudgetFixedTimes& f);

constexpr int kBudgetFirstMaterial = 2000;

Budget compute_budget(const GantryModel& g, const brdf::Model& model, const BudgetOptions& o);
nlohmann::json to_json(const Budget& b);
// The table as text (markdown), one row per n; its head and one row alone, for printing as they come.
std::string budget_table(const Budget& b);
std::string budget_table_head();
std::string budget_table_row(const BudgetRow& r);
// Time and error against n as a PNG (gnuplot); false, with the reason in *why, when it cannot be drawn.
bool budget_plot(const Budget& b, const std::filesystem::path& png, std::string* why);

}  // namespace gantry::daemon
