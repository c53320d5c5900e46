#pragma once
// Subcommands of `brdf`. Each registers its options on the app and returns the action to run after
// parsing. Actions return the process exit code: 0 success, 2 bad input (InputError), 1 other failure.
#include <functional>

#include <CLI/CLI.hpp>

#include "cli/run_tool.h"

namespace brdf::cli {

using ::cli::finite_in;
using ::cli::finite_positive;

using Action = std::function<int()>;

Action add_train(CLI::App& app);
Action add_info(CLI::App& app);
Action add_directions(CLI::App& app);
Action add_reconstruct(CLI::App& app);
Action add_eval(CLI::App& app);
Action add_render(CLI::App& app);
Action add_stress(CLI::App& app);
Action add_crossval(CLI::App& app);
Action add_report(CLI::App& app);

}  // namespace brdf::cli
