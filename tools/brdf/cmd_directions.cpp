#include <chrono>
#include <cstdio>
#include <memory>

#include "base/error.h"
#include "base/output_file.h"
#include "commands.h"
#include "brdf/dirs_file.h"
#include "brdf/sphere_mode.h"

namespace brdf::cli {
namespace {

struct DirectionsArgs {
  std::string model, mode = "point", mask, out, objective = "replay";
  int n = 0, restarts = 50, candidates = 500;
  std::uint64_t seed = 1;
};

int run_sphere(const Model& model, const DirectionsArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const SliceGrams g = slice_grams(model);
  const Objective obj = a.objective == "condition" ? Objective::condition_number : Objective::replay;
  const RidgeSettings s{model.components(), 40.0};
  const SliceSet set = optimize_slices(model, g, a.n, obj == Objective::replay ? SliceObjective::replay
                                                                                : SliceObjective::condition_number, s);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json dirs = nlohmann::json::array();
  for (int j : set.slices) dirs.push_back({{"theta_d_deg", j}});
  write_json(a.out, {{"mode", "sphere"}, {"n", a.n}, {"directions", dirs}, {"objective", a.objective},
                     {"objective_value", set.objective}, {"components_used", s.components},
                     {"model_checksum", model.checksum_hex()}, {"seconds", secs}});
  std::printf("sphere mode, n = %d images: theta_d =", a.n);
  for (int j : set.slices) std::printf(" %d", j);
  std::printf(" deg (%s %.6g), %.1f s\n", a.objective.c_str(), set.objective, secs);
  return 0;
}

int run_directions(const DirectionsArgs& a) {
  const Model model = Model::open(a.model);
  if (a.mode == "sphere") return run_sphere(model, a);
  std::vector<std::uint8_t> mask;
  OptimizerOptions o;
  o.n = a.n;
  o.restarts = a.restarts;
  o.candidates = a.candidates;
  o.seed = a.seed;
  o.objective = a.objective == "condition" ? Objective::condition_number : Objective::replay;
  if (!a.mask.empty()) {
    mask = read_mask(a.mask);
    o.mask = &mask;
  }
  check_output_target(a.out, "DIRS.json");
  const auto t0 = std::chrono::steady_clock::now();
  const DirectionSet s = optimize_directions(model, o);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_json(a.out, dirs_json(model, s, {{"seed", a.seed}, {"restarts", a.restarts}, {"candidates", a.candidates},
                                         {"objective", a.objective}, {"objective_value", s.objective},
                                         {"best_restart", s.restart}, {"seconds", secs}}));
  int reached = 0;
  for (double k : s.restart_objective) reached += k <= s.objective * (1 + 1e-6);
  std::printf("n = %d: condition number %.6g with %d components (restart %d; %d of %d restarts reach it), %.1f s\n",
              a.n, s.condition_number, s.components_used, s.restart, reached, a.restarts, secs);
  for (std::int32_t r : s.rows) {
    const merl::Cell c = merl::cell_of(model.cells()[static_cast<std::size_t>(r)]);
    const auto j = direction_json(c);
    std::printf("  theta_h %7.3f  theta_d %3.0f  phi_d %3.0f deg   cell [%d, %d, %d]\n", j["theta_h_deg"].get<double>(),
                j["theta_d_deg"].get<double>(), j["phi_d_deg"].get<double>(), c.theta_h, c.theta_d, c.phi_d);
  }
  return 0;
}

}  // namespace

Action add_directions(CLI::App& app) {
  auto a = std::make_shared<DirectionsArgs>();
  app.add_option("--model", a->model, "The model file")->required();
  app.add_option("-n", a->n, "Number of directions")->required()->check(CLI::Range(1, 1000));
  app.add_option("--restarts", a->restarts, "Random restarts")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--candidates", a->candidates, "Random candidates per added point")->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app.add_option("--seed", a->seed, "Seed")->capture_default_str();
  app.add_option("--mode", a->mode, "point (one cell per measurement) or sphere (one theta_d slice per image, Sec. 9)")
      ->check(CLI::IsMember({"point", "sphere"}))
      ->capture_default_str();
  app.add_option("--objective", a->objective,
                 "replay (expected error over the training set, k = n, eta = 40) or condition (the paper's kappa)")
      ->check(CLI::IsMember({"replay", "condition"}))
      ->capture_default_str();
  app.add_option("--mask", a->mask, "MASK.bin: only cells the gantry can measure");
  app.add_option("--out", a->out, "DIRS.json to write")->required();
  return [a] { return run_directions(*a); };
}

}  // namespace brdf::cli
