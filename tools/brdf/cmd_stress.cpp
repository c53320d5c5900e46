#include <cstdio>
#include <memory>

#include "brdf/stress.h"
#include "commands.h"
#include "brdf/dirs_file.h"
#include "pipeline_args.h"

namespace brdf::cli {
namespace {

struct StressArgs {
  std::string model, reconstruction = "best", json;
  int n = 20, observations = 30;
  std::uint64_t seed = 1;
};

int run_stress_cmd(const StressArgs& a) {
  const Model model = Model::open(a.model);
  const auto cases = run_stress(model, a.n, a.observations, a.seed, reconstruction_options(a.reconstruction, 0, 0));
  std::printf("stress test: %d samples, %d replayed training observations, %s reconstruction, seed %llu\n", a.n,
              a.observations, a.reconstruction.c_str(), static_cast<unsigned long long>(a.seed));
  nlohmann::json j = nlohmann::json::array();
  bool all = true;
  for (const auto& c : cases) {
    all &= c.ok;
    if (c.expect == "finite")
      std::printf("  %-4s %-44s mapped RMSE %.4f\n", c.ok ? "ok" : "FAIL", c.name.c_str(), c.mapped_rmse);
    else
      std::printf("  %-4s %-44s %s\n", c.ok ? "ok" : "FAIL", c.name.c_str(), c.ok ? c.detail.c_str() : "no error raised");
    j.push_back({{"case", c.name}, {"expect", c.expect}, {"ok", c.ok}, {"mapped_rmse", c.mapped_rmse}, {"detail", c.detail}});
  }
  if (!a.json.empty()) write_json(a.json, {{"model_checksum", model.checksum_hex()}, {"seed", a.seed}, {"cases", j}});
  return all ? 0 : 1;
}

}  // namespace

Action add_stress(CLI::App& app) {
  auto a = std::make_shared<StressArgs>();
  app.add_option("--model", a->model, "The model file")->required();
  app.add_option("-n", a->n, "Samples per reconstruction")->capture_default_str()->check(CLI::Range(2, 1000));
  app.add_option("--observations", a->observations, "Training observations replayed")->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--reconstruction", a->reconstruction, "paper, best or ridge")->capture_default_str();
  app.add_option("--seed", a->seed, "Seed of the cells and the noise")->capture_default_str();
  app.add_option("--json", a->json, "Write the results");
  return [a] { return run_stress_cmd(*a); };
}

}  // namespace brdf::cli
