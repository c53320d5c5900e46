#include <cstdio>
#include <memory>
#include <optional>

#include "base/error.h"
#include "base/output_file.h"
#include "brdf/evaluation.h"
#include "brdf/material_source.h"
#include "commands.h"
#include "test_materials.h"
#include "brdf/direction_source.h"
#include "brdf/dirs_file.h"
#include "brdf/holdout_sets.h"
#include "eval_runner.h"
#include "pipeline_args.h"

namespace brdf::cli {
namespace {

using Json = nlohmann::json;

// "mean/max/fraction" of a result's image error, or "-".
std::string image_column(const Json& r) {
  if (!r.contains("image")) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.2f/%d/%.3f", r["image"]["mean_levels"].get<double>(), r["image"]["max_levels"].get<int>(),
                r["image"]["fraction_over_4"].get<double>());
  return b;
}

struct EvalArgs {
  std::string model, directions, ns, reconstruction = "best", json, mask, objective = "replay", mode = "point";
  std::vector<std::string> test;
  int restarts = 50, candidates = 500, random_draws = 20, components = 0, image_size = 128;
  double eta = 0;
  std::uint64_t seed = 1;
};

// The sample counts: -n, else a file's own, industry's 5, sphere mode's 1, 2, 5, or 1, 2, 5, 10, 20.
std::vector<int> eval_counts(const EvalArgs& a, int file_n) {
  if (!a.ns.empty()) return parse_ns(a.ns);
  if (file_n > 0) return {file_n};
  if (a.directions == "industry") return {5};
  if (a.mode == "sphere") return {1, 2, 5};
  return {1, 2, 5, 10, 20};
}

DirectionRequest eval_request(const EvalArgs& a, std::vector<std::uint8_t>& mask) {
  DirectionRequest req;
  req.set = a.directions;
  req.restarts = a.restarts;
  req.candidates = a.candidates;
  req.seed = a.seed;
  req.random_draws = a.random_draws;
  if (a.objective != "replay" && a.objective != "condition")
    throw InputError("--objective \"" + a.objective + "\": expected replay or condition");
  req.objective = a.objective == "replay" ? Objective::replay : Objective::condition_number;
  if (!a.mask.empty()) {
    mask = read_mask(a.mask);
    req.mask = &mask;
  }
  return req;
}

void eval_sphere(const Model& model, const EvalArgs& a, const std::vector<TestMaterial>& tests, Pipeline pipeline,
                 const std::vector<int>& ns, const ImageCheck* img, Json& report) {
  std::printf("%-10s %4s %10s %6s %10s %18s\n", "method", "n", "RMSE", "k", "eta", "image mean/max/>4");
  const SphereData data = prepare_sphere_data(model, tests);
  for (const Json& r : evaluate_sphere_sets(model, data, a.directions, a.objective, pipeline, ns, tests, img)) {
    report["results"].push_back(r);
    std::printf("%-10s %4d %10.4f %6d %10.4g %18s   theta_d:", a.directions.c_str(), r["n"].get<int>(),
                r["mean_mapped_rmse"].get<double>(), r["components"].get<int>(), r["eta"].get<double>(),
                image_column(r).c_str());
    for (const auto& d : r["directions"]) std::printf(" %g", d["theta_d_deg"].get<double>());
    std::printf("\n");
  }
}

void eval_points(const Model& model, const std::vector<TestMaterial>& tests, const DirectionRequest& req,
                 const ReconstructionOptions& ro, bool ward, const std::vector<int>& ns, const std::string& method,
                 const ImageCheck* img, Json& report) {
  std::printf("%-10s %4s %10s %6s %10s %12s %18s\n", "method", "n", "RMSE", "k", "eta", "kappa", "image mean/max/>4");
  for (int n : ns) {
    const Json r = evaluate_point_set(model, tests, req, ro, ward, n, method, img);
    report["results"].push_back(r);
    std::printf("%-10s %4d %10.4f %6s %10s %12.4g %18s\n", method.c_str(), n, r["mean_mapped_rmse"].get<double>(),
                r.contains("components") ? std::to_string(r["components"].get<int>()).c_str() : "-",
                r.contains("eta") ? std::to_string(r["eta"].get<double>()).substr(0, 8).c_str() : "-",
                r["condition_number"].get<double>(), image_column(r).c_str());
  }
}

int run_eval(const EvalArgs& a) {
  const Model model = Model::open(a.model);
  if (a.reconstruction != "paper" && a.reconstruction != "best" && a.reconstruction != "ridge" && a.reconstruction != "ward")
    throw InputError("--reconstruction \"" + a.reconstruction + "\": expected paper, best, ridge or ward");
  const bool ward = a.reconstruction == "ward";  // the parametric baseline instead of eq. 12
  const ReconstructionOptions ro = reconstruction_options(ward ? "best" : a.reconstruction, a.components, a.eta);
  const int file_n = file_direction_count(a.directions);
  if (a.mode != "point" && a.mode != "sphere") throw InputError("--mode \"" + a.mode + "\": expected point or sphere");
  const std::vector<int> ns = eval_counts(a, file_n);
  std::vector<std::uint8_t> mask;
  const DirectionRequest req = eval_request(a, mask);

  const auto owned = open_test_materials(a.test);
  if (!a.json.empty()) check_output_target(a.json, "REPORT.json");
  std::vector<const Material*> mats;
  for (const auto& m : owned) mats.push_back(m.get());
  const auto tests = prepare_test_materials(model, mats);
  std::optional<ImageCheck> images;
  if (a.image_size > 0) images = prepare_image_check(mats, a.image_size);
  const ImageCheck* img = images ? &*images : nullptr;

  Json report{{"model", a.model},
              {"model_checksum", model.checksum_hex()},
              {"directions", a.directions},
              {"reconstruction", a.reconstruction},
              {"seed", a.seed},
              {"restarts", a.restarts},
              {"objective", a.objective},
              {"candidates", a.candidates},
              {"random_draws", a.random_draws},
              {"test_materials", Json::array()},
              {"results", Json::array()}};
  double proj = 0;
  for (const auto& t : tests) {
    report["test_materials"].push_back(t.name);
    proj += projection_rmse(model, t).sum();
  }
  report["projection_bound"] = proj / (3.0 * tests.size());
  report["mode"] = a.mode;
  if (a.mode == "sphere") {
    if (ward) throw InputError("--reconstruction ward is for point mode");
    eval_sphere(model, a, tests, ro.pipeline, ns, img, report);
  } else {
    eval_points(model, tests, req, ro, ward, ns, file_n > 0 ? "file" : a.directions, img, report);
  }
  std::printf("projection onto all %d components: %.4f\n", model.components(), report["projection_bound"].get<double>());
  if (!a.json.empty()) write_json(a.json, report);
  return 0;
}

}  // namespace

Action add_eval(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  app.add_option("--model", a->model, "The model file")->required();
  app.add_option("--test", a->test, "Test materials: MERL .binary, NBRDF .json, folders, or sample:NAME (a reference sample)")->required();
  app.add_option("--directions", a->directions, "table1, industry, random, optimized, or a DIRS.json file")->required();
  app.add_option("-n", a->ns, "Comma-separated sample counts (default 1,2,5,10,20; industry 5; a file its own n)");
  app.add_option("--reconstruction", a->reconstruction, "paper (eq. 12, k = n, eta = 40), best (held-out eta, kernel prior), ridge (held-out k and eta, eq. 12), or ward (an isotropic Ward fit per channel)")->capture_default_str();
  app.add_option("--components", a->components, "Override k, the number of components used")->check(CLI::Range(1, 100000));
  app.add_option("--eta", a->eta, "Override the ridge parameter eta")->check(finite_positive());
  app.add_option("--restarts", a->restarts, "Optimiser restarts (optimized)")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--candidates", a->candidates, "Random candidates per added point (optimized)")->capture_default_str()->check(CLI::Range(1, 1000000));
  app.add_option("--seed", a->seed, "Seed of the optimiser and of random directions")->capture_default_str();
  app.add_option("--random-draws", a->random_draws, "Draws averaged for random directions")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--mask", a->mask, "MASK.bin: only these cells may be chosen (optimized, random)");
  app.add_option("--objective", a->objective,
                 "optimized: replay (expected error over the training set) or condition (the paper's kappa)")
      ->capture_default_str();
  app.add_option("--mode", a->mode, "point, or sphere (theta_d slices; sets table2, optimized, DIRS.json)")
      ->capture_default_str();
  app.add_option("--image-size", a->image_size,
                 "Sphere size [px] of the rendered-image error (paper Fig. 2 lights, 8-bit sRGB); 0 skips it")
      ->capture_default_str()->check(CLI::Range(0, 2048));
  app.add_option("--json", a->json, "Write REPORT.json");
  return [a] { return run_eval(*a); };
}

}  // namespace brdf::cli
