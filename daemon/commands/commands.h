#pragma once
// gantryd subcommands (docs/cli.md). Each registers its options and returns the action to run.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/run_tool.h"
#include "gantryd/engine/plan_cache.h"

namespace gantry::daemon::cli {

using ::cli::finite_in;
using ::cli::finite_positive;

using Action = std::function<int()>;

Action add_plan(CLI::App& app);
Action add_reachable(CLI::App& app);
Action add_dry_run(CLI::App& app);
Action add_check(CLI::App& app);
// The service itself: `gantryd --config FILE ...` without a subcommand.
Action add_serve(CLI::App& app);
Action add_soak(CLI::App& app);
Action add_budget(CLI::App& app);
Action add_qc_study(CLI::App& app);

// --plan-cache DIR and --no-plan-cache (docs/cli.md, "The plan cache"), and the folder they name: DIR,
// else the user's cache folder; none with --no-plan-cache (InputError if both are given).
void add_plan_cache_options(CLI::App& app, std::string& folder, bool& off);
std::optional<std::filesystem::path> plan_cache_folder(const std::string& folder, bool off);
// The cache in that folder, for the commands that plan themselves.
std::optional<PlanCache> plan_cache_of(const std::string& folder, bool off);

}  // namespace gantry::daemon::cli
