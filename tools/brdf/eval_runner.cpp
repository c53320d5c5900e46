#include "eval_runner.h"

#include "brdf/direction_sets.h"
#include "brdf/error.h"
#include "brdf/dirs_file.h"

namespace brdf::cli {

using Json = nlohmann::json;

Json evaluate_point_set(const Model& model, const std::vector<TestMaterial>& tests, const DirectionRequest& req,
                        const ReconstructionOptions& ro, bool ward, int n, const std::string& method) {
  const auto draws = resolve_directions(model, req, n);
  std::vector<Eigen::Vector3d> per(tests.size(), Eigen::Vector3d::Zero());
  double kappa = 0;
  RidgeSettings s;
  for (const auto& d : draws) {
    s = choose_settings(model, d.rows, ro);
    kappa += d.condition_number / draws.size();
    for (std::size_t t = 0; t < tests.size(); ++t)
      per[t] += (ward ? evaluate_ward(model, tests[t], d.rows) : evaluate_rows(model, tests[t], d.rows, s)) / draws.size();
  }
  double mean = 0;
  Json per_material = Json::object();
  for (std::size_t t = 0; t < tests.size(); ++t) {
    mean += per[t].sum();
    per_material[tests[t].name] = {per[t](0), per[t](1), per[t](2)};
  }
  mean /= 3.0 * tests.size();
  Json r{{"method", method}, {"n", n}, {"mean_mapped_rmse", mean}, {"per_material", per_material},
         {"condition_number", kappa}};
  if (draws.size() == 1) {
    Json dirs = Json::array();
    for (const auto& c : draws[0].cells) dirs.push_back(direction_json(c));
    r["directions"] = dirs;
    if (!ward) {
      r["components"] = s.components;
      r["eta"] = s.eta;
    }
  } else {
    r["draws"] = draws.size();
  }
  return r;
}

SphereData prepare_sphere_data(const Model& model, const std::vector<TestMaterial>& tests) {
  SphereData d{slice_grams(model), {}};
  for (const auto& t : tests) d.projections.push_back(slice_projections(model, t));
  return d;
}

std::vector<Json> evaluate_sphere_sets(const Model& model, const SphereData& data, const std::string& set,
                                       const std::string& objective, Pipeline pipeline, const std::vector<int>& ns,
                                       const std::vector<TestMaterial>& tests) {
  const SliceGrams& g = data.grams;
  const auto& b = data.projections;
  std::vector<Json> out;
  for (int n : ns) {
    std::vector<int> slices;
    if (set == "table2") {
      for (double td : table2_theta_d_rad(n)) slices.push_back(merl::lookup({0, td, 0}).theta_d);
      if (slices.empty()) throw InputError("--directions table2: Table 2 has sets for n = 1, 2, 5, not " + std::to_string(n));
    } else if (set == "optimized") {
      slices = optimize_slices(model, g, n, objective == "condition" ? SliceObjective::condition_number : SliceObjective::replay,
                               {model.components(), 40.0})
                   .slices;
    } else {
      const DirsFile f = read_dirs(set);
      if (f.mode != "sphere") throw InputError(set + ": not a sphere-mode set");
      if (static_cast<int>(f.slices.size()) != n)
        throw InputError(set + ": holds " + std::to_string(f.slices.size()) + " slices, asked for n = " + std::to_string(n));
      slices = f.slices;
    }
    const RidgeSettings s = choose_slice_settings(model, pipeline);
    double mean = 0;
    Json per = Json::object();
    for (std::size_t t = 0; t < tests.size(); ++t) {
      const Eigen::Vector3d e = evaluate_slices(model, g, b[t], tests[t], slices, s);
      mean += e.sum();
      per[tests[t].name] = {e(0), e(1), e(2)};
    }
    mean /= 3.0 * tests.size();
    Json dirs = Json::array();
    for (int j : slices) dirs.push_back({{"theta_d_deg", j}});
    out.push_back({{"method", set}, {"mode", "sphere"}, {"n", n}, {"mean_mapped_rmse", mean}, {"per_material", per},
                   {"directions", dirs}, {"components", s.components}, {"eta", s.eta}});
  }
  return out;
}

}  // namespace brdf::cli
