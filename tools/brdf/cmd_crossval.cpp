// k-fold cross-validation over a whole material set: fold f holds out every k-th material (sorted by
// name, starting at f), trains a model on the rest, and evaluates a direction set and reconstruction
// on the held-out ones. Nothing is tuned to one fixed split of 10 test materials.
#include "base/output_file.h"
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>

#include <spdlog/spdlog.h>

#include "base/error.h"
#include "brdf/evaluation.h"
#include "brdf/material_source.h"
#include "brdf/training.h"
#include "commands.h"
#include "brdf/direction_source.h"
#include "brdf/dirs_file.h"
#include "brdf/holdout_sets.h"
#include "pipeline_args.h"

namespace brdf::cli {
namespace {

using Json = nlohmann::json;

struct CrossvalArgs {
  std::vector<std::string> materials;
  std::string directions = "optimized", reconstruction = "best", ns = "5,10,20", json, scratch;
  int folds = 10, restarts = 50;
  std::uint64_t seed = 1;
};

int run_crossval(const CrossvalArgs& a) {
  std::vector<std::filesystem::path> paths(a.materials.begin(), a.materials.end());
  const auto owned = open_materials(paths);
  if (!a.json.empty()) check_output_target(a.json, "cross-validation results");
  if (a.folds < 2 || a.folds > static_cast<int>(owned.size()))
    throw InputError("--folds " + std::to_string(a.folds) + " outside [2, " + std::to_string(owned.size()) + "]");
  const std::vector<int> ns = parse_ns(a.ns);
  const ReconstructionOptions ro = reconstruction_options(a.reconstruction, 0, 0);
  const std::filesystem::path scratch = a.scratch.empty() ? std::filesystem::temp_directory_path() : std::filesystem::path(a.scratch);
  const auto model_path = scratch / ("brdf-crossval-" + std::to_string(::getpid()) + ".model");

  std::map<int, std::vector<double>> errors;  // n -> per held-out material, mean over channels
  Json folds = Json::array();
  for (int f = 0; f < a.folds; ++f) {
    std::vector<const Material*> train, test;
    for (std::size_t i = 0; i < owned.size(); ++i)
      (static_cast<int>(i % a.folds) == f ? test : train).push_back(owned[i].get());
    spdlog::info("fold {}: training on {}, testing {}", f, train.size(), test.size());
    TrainOptions opt;
    opt.source = "crossval fold " + std::to_string(f);
    write_model(model_path, train_model(train, {}, opt));
    const Model model = Model::open(model_path);
    std::filesystem::remove(model_path);  // the mapping stays valid until the model is closed
    const auto tests = prepare_test_materials(model, test);
    DirectionRequest req;
    req.set = a.directions;
    req.restarts = a.restarts;
    req.seed = a.seed;
    Json fold{{"fold", f}, {"test_materials", Json::array()}, {"results", Json::array()}};
    for (const auto& t : tests) fold["test_materials"].push_back(t.name);
    for (int n : ns) {
      const auto draws = resolve_directions(model, req, n);
      double mean = 0;
      for (const auto& t : tests) {
        double e = 0;
        for (const auto& d : draws) e += evaluate_rows(model, t, d.rows, choose_settings(model, d.rows, ro)).mean();
        e /= draws.size();
        errors[n].push_back(e);
        mean += e / tests.size();
      }
      fold["results"].push_back({{"n", n}, {"mean_mapped_rmse", mean}});
      std::printf("fold %2d  n = %2d  %.4f\n", f, n, mean);
    }
    folds.push_back(fold);
  }
  Json summary = Json::array();
  std::printf("cross-validated mean mapped RMSE (%d folds, %zu materials, %s, %s):\n", a.folds, owned.size(),
              a.directions.c_str(), a.reconstruction.c_str());
  for (int n : ns) {
    const auto& v = errors[n];
    double m = 0, s2 = 0;
    for (double e : v) m += e / v.size();
    for (double e : v) s2 += (e - m) * (e - m) / std::max<std::size_t>(v.size() - 1, 1);
    std::printf("  n = %2d  %.4f  (std over materials %.4f)\n", n, m, std::sqrt(s2));
    summary.push_back({{"n", n}, {"mean_mapped_rmse", m}, {"std_over_materials", std::sqrt(s2)}});
  }
  if (!a.json.empty())
    write_json(a.json, {{"folds", a.folds}, {"directions", a.directions}, {"reconstruction", a.reconstruction},
                        {"seed", a.seed}, {"restarts", a.restarts}, {"per_fold", folds}, {"summary", summary}});
  return 0;
}

}  // namespace

Action add_crossval(CLI::App& app) {
  auto a = std::make_shared<CrossvalArgs>();
  app.add_option("--materials", a->materials, "The whole material set (files or folders)")->required();
  app.add_option("--folds", a->folds, "Number of folds")->capture_default_str()->check(CLI::Range(2, 1000));
  app.add_option("--directions", a->directions, "table1, industry, random, optimized (re-run per fold)")->capture_default_str();
  app.add_option("--reconstruction", a->reconstruction, "paper, best or ridge")->capture_default_str();
  app.add_option("-n", a->ns, "Comma-separated sample counts")->capture_default_str();
  app.add_option("--restarts", a->restarts, "Optimiser restarts")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--seed", a->seed, "Seed")->capture_default_str();
  app.add_option("--scratch", a->scratch, "Folder for the temporary fold models (default: the temp folder)");
  app.add_option("--json", a->json, "Write the per-fold and summary results");
  return [a] { return run_crossval(*a); };
}

}  // namespace brdf::cli
