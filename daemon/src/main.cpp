// gantryd: the acquisition controller (docs/cli.md). This version plans, exports the reachable cells,
// and runs whole scans on the simulated gantry; the HTTP service comes with the daemon.
#include <cstdio>
#include <exception>

#include <spdlog/spdlog.h>

#include "brdf/error.h"
#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"gantryd - gantry reflectance acquisition controller"};
  app.require_subcommand(1);
  app.fallthrough();
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Log progress to standard error");
  std::vector<std::pair<CLI::App*, gantry::daemon::cli::Action>> commands;
  auto add = [&](const char* name, const char* help, gantry::daemon::cli::Action (*fn)(CLI::App&)) {
    CLI::App* sub = app.add_subcommand(name, help);
    commands.emplace_back(sub, fn(*sub));
  };
  add("plan", "Plan poses and scan order for a direction set; moves nothing", gantry::daemon::cli::add_plan);
  add("reachable", "Export the MERL cells this gantry can measure (MASK.bin)", gantry::daemon::cli::add_reachable);
  add("dry-run", "A whole scan in one process on the simulated gantry", gantry::daemon::cli::add_dry_run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  spdlog::set_level(verbose ? spdlog::level::info : spdlog::level::warn);
  spdlog::set_pattern("[%H:%M:%S.%e] %v");
  for (auto& [sub, action] : commands) {
    if (!sub->parsed()) continue;
    try {
      return action();
    } catch (const brdf::InputError& e) {
      std::fprintf(stderr, "gantryd %s: error: %s\n", sub->get_name().c_str(), e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gantryd %s: failure: %s\n", sub->get_name().c_str(), e.what());
      return 1;
    }
  }
  return 2;
}
