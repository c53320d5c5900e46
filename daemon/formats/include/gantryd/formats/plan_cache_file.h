#pragma once
// A planned scan, as the engine keeps it and as the plan cache stores it between processes
// (docs/cli.md, "The plan cache").
//
// An entry is one JSON document
//   {"format": "gantryd-plan-cache 1", "key": KEY, "checksum": HEX, "plan": BODY}
// where HEX is XXH3-64 of BODY's compact text. Read back it is checked whole: the format, the key
// (every input that decides the plan), the checksum, then every field of BODY against the gantry it was
// planned on, so that a torn, edited or foreign entry is refused, never trusted.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "brdf/merl_grid.h"
#include "gantry/config.h"
#include "gantry/pose_planner.h"

namespace gantry::daemon {

struct ScanPlan {
  std::vector<brdf::merl::Cell> cells;          // the direction set's cells, in the set's order
  std::vector<brdf::HalfDiff> directions;       // their bin-start angles (merl::cell_angles), same order
  double condition_number = 0;                  // of the set on the model
  Plan plan;
  std::optional<std::int64_t> reachable_cells;  // cells of the reachable mask, when it was computed
  nlohmann::json json;                          // PLAN.json
};

// Everything that decides a plan.
struct PlanCacheKey {
  std::string program;         // the planning program's identity (a checksum of its executable)
  std::string model_checksum;  // brdf::Model::checksum_hex()
  std::string config_hash;     // GantryConfig::hash
  std::string set;             // a named direction set (files are never cached: they change)
  int n = 0;
  std::uint64_t seed = 0;
  int restarts = 0;

  nlohmann::json json() const;
  std::string file_name() const;  // 16 hex digits of the key's checksum, then ".json"
};

// The entry's text.
std::string plan_cache_entry(const PlanCacheKey& key, const ScanPlan& plan);
// The plan of an entry; InputError "FILE: WHAT" when `text` is not a whole entry of `key` planned on `g`.
ScanPlan parse_plan_cache_entry(std::string_view text, const PlanCacheKey& key, const GantryConfig& g,
                                const std::string& file);
// BODY alone (its checksum already checked), the same checks.
ScanPlan parse_plan_cache_body(const nlohmann::json& body, const GantryConfig& g, const std::string& file);

}  // namespace gantry::daemon
