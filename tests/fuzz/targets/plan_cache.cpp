// A plan cache entry (gantryd/formats/plan_cache_file.h) read back against the default simulated
// gantry: the whole entry (format, key, checksum) and, when the bytes are JSON, its body alone, so that
// the body's reader is reached without a matching checksum.
#include <filesystem>

#include "base/error.h"
#include "base/input_file.h"
#include "fuzz_target.h"
#include "gantry/config.h"
#include "gantryd/formats/plan_cache_file.h"

FUZZ_TARGET(plan_cache) {
  static const gantry::GantryConfig g =
      gantry::load_gantry_config((std::filesystem::path(GANTRY_SOURCE_DIR) / "config" / "sim.json").string());
  static const gantry::daemon::PlanCacheKey key{"program", "model", g.hash, "optimized", 4, 1, 2};
  const std::string text = fuzz_bytes(data, size);
  try {
    const auto s = gantry::daemon::parse_plan_cache_entry(text, key, g, "entry.json");
    if (s.cells.size() != s.directions.size()) __builtin_trap();
  } catch (const brdf::InputError&) {
  }
  try {
    const auto j = brdf::parse_json_input(text, "entry.json");
    const auto s = gantry::daemon::parse_plan_cache_body(j.is_object() && j.contains("plan") ? j["plan"] : j, g, "entry.json");
    for (const auto& p : s.plan.poses)
      if (p.index < 0 || static_cast<std::size_t>(p.index) >= s.cells.size() || p.pose.axes.size() != g.axes.size())
        __builtin_trap();
  } catch (const brdf::InputError&) {
  }
  return 0;
}
