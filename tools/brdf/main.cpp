// brdf: learn reflectance models and inspect them (docs/cli.md).
#include <cstdio>
#include <exception>

#include <spdlog/spdlog.h>

#include "brdf/error.h"
#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"brdf - reflectance estimation toolkit (Nielsen, Jensen and Ramamoorthi 2015)"};
  app.require_subcommand(1);
  app.fallthrough();
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Log progress to standard error");
  std::vector<std::pair<CLI::App*, brdf::cli::Action>> commands;
  auto add = [&](const char* name, const char* help, brdf::cli::Action (*fn)(CLI::App&)) {
    CLI::App* sub = app.add_subcommand(name, help);
    commands.emplace_back(sub, fn(*sub));
  };
  add("train", "Learn the PCA model from MERL, NBRDF or built-in analytic materials", brdf::cli::add_train);
  add("info", "Print a model's grid, training set, components and explained variance", brdf::cli::add_info);
  add("directions", "Optimise sampling directions on a model (condition number, Sec. 4)", brdf::cli::add_directions);
  add("reconstruct", "Reconstruct a full MERL BRDF from measured samples (eq. 12)", brdf::cli::add_reconstruct);
  add("eval", "Accuracy of a direction set and reconstruction on test materials", brdf::cli::add_eval);
  add("render", "Render a material on a sphere with the paper's two lights (PNG)", brdf::cli::add_render);
  add("stress", "Numerical stress test of the reconstruction on a model", brdf::cli::add_stress);
  add("crossval", "k-fold cross-validation of directions and reconstruction over a material set", brdf::cli::add_crossval);
  add("report", "The whole accuracy report: every method, plots, renderings, accuracy.md (slow)", brdf::cli::add_report);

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
      std::fprintf(stderr, "brdf %s: error: %s\n", sub->get_name().c_str(), e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "brdf %s: failure: %s\n", sub->get_name().c_str(), e.what());
      return 1;
    }
  }
  return 2;
}
