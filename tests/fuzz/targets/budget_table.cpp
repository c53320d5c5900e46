// A budget's JSON (gantryd/formats/budget_table.h), as `gantryd budget --data` reads a service's cache.
#include "base/error.h"
#include "base/input_file.h"
#include "fuzz_target.h"
#include "gantryd/formats/budget_table.h"

FUZZ_TARGET(budget_table) {
  try {
    const auto t = gantry::daemon::budget_table_from_json(brdf::parse_json_input(fuzz_bytes(data, size), "budget.json"), "budget.json");
    for (std::size_t i = 0; i < t.rows.size(); ++i)
      if (t.rows[i].n != static_cast<int>(i) + 1 || t.rows[i].planned_time_s < 0) __builtin_trap();
  } catch (const brdf::InputError&) {
  }
  return 0;
}
