#pragma once
// The rows of a budget (`gantryd budget --json`, a service's DATA/cache/budget-*.json; scan_budget.h):
// scan time and expected error per n, and how they were computed. Read back by `gantryd budget --data`
// to print a service's budget without computing it again.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gantry::daemon {

struct BudgetRow {
  int n = 0;
  double planned_time_s = 0;
  double expected_mapped_rmse = 0;  // mean over the materials
  double expected_mapped_rmse_se = 0;  // its standard error, sd / sqrt(materials) (0 for one material)
  double worst_mapped_rmse = 0;     // largest over the materials
  double condition_number = 0;      // infinity for a rank-deficient set (null in JSON)
  int unreachable = 0;
};

// What decides a budget's numbers besides the model and the gantry.
struct BudgetSettings {
  int restarts = 0;
  std::uint64_t seed = 0;
  int materials = 0;  // how many the error is averaged over
  std::string over;   // which, in words: "12 materials of DIR" or "12 analytic materials (analytic:2000..)"
};

struct BudgetTable {
  std::vector<BudgetRow> rows;  // n = 1, 2, ... in order
  BudgetSettings settings;
};

// InputError naming `where` and the field (rows/3/n), the value and the bound.
BudgetTable budget_table_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace gantry::daemon
