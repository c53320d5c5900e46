#include "eval_runner.h"

#include "base/error.h"
#include "brdf/direction_sets.h"
#include "brdf/dirs_file.h"
#include "brdf/named_sets.h"

namespace brdf::cli {

using Json = nlohmann::json;

namespace {

// Mean of the means, largest of the largest, mean of the fractions; per material as well.
struct ImageTally {
  std::vector<double> mean, over;
  std::vector<int> max;
  std::vector<int> count;
  explicit ImageTally(std::size_t materials) : mean(materials), over(materials), max(materials), count(materials) {}
  void add(std::size_t t, const ImageDifference& d) {
    mean[t] += d.mean_levels;
    over[t] += d.fraction_over_4;
    max[t] = std::max(max[t], d.max_levels);
    ++count[t];
  }
  Json json(const std::vector<TestMaterial>& tests, int size_px) const {
    Json per = Json::object();
    double m = 0, o = 0;
    int mx = 0;
    for (std::size_t t = 0; t < tests.size(); ++t) {
      const double c = std::max(count[t], 1);
      per[tests[t].name] = {{"mean_levels", mean[t] / c}, {"max_levels", max[t]}, {"fraction_over_4", over[t] / c}};
      m += mean[t] / c;
      o += over[t] / c;
      mx = std::max(mx, max[t]);
    }
    const double n = std::max<std::size_t>(tests.size(), 1);
    return {{"size_px", size_px}, {"mean_levels", m / n}, {"max_levels", mx}, {"fraction_over_4", o / n},
            {"renders_per_material", count.empty() ? 0 : count[0]}, {"per_material", per}};
  }
};

}  // namespace

ImageCheck prepare_image_check(const std::vector<const Material*>& materials, int size_px) {
  ImageCheck c;
  c.options.size_px = size_px;
  for (const Material* m : materials) c.references.push_back(render_sphere(*m, c.options));
  return c;
}

Json evaluate_point_set(const Model& model, const std::vector<TestMaterial>& tests, const DirectionRequest& req,
                        const ReconstructionOptions& ro, bool ward, int n, const std::string& method,
                        const ImageCheck* images) {
  const auto draws = resolve_directions(model, req, n);
  std::vector<Eigen::Vector3d> per(tests.size(), Eigen::Vector3d::Zero());
  double kappa = 0;
  int flagged = 0;
  RidgeSettings s;
  ImageTally tally(tests.size());
  for (std::size_t di = 0; di < draws.size(); ++di) {
    const auto& d = draws[di];
    s = choose_settings(model, d.rows, ro);
    kappa += d.condition_number / draws.size();
    for (std::size_t t = 0; t < tests.size(); ++t) {
      if (ward) {
        per[t] += evaluate_ward(model, tests[t], d.rows) / draws.size();
        continue;
      }
      const Eigen::MatrixXd y = material_targets(model, tests[t], d.rows);
      flagged += static_cast<int>(find_outliers(model, d.rows, y, nullptr, ro.outliers).rejected.size());
      const Reconstruction r = reconstruct_rows(model, d.rows, y, nullptr, s, false);
      per[t] += mapped_rmse(model, tests[t], r.coefficients()) / draws.size();
      if (images && static_cast<int>(di) < images->max_draws) {
        const ReconstructedMaterial rm(tests[t].name, r);
        tally.add(t, image_difference(render_sphere(rm, images->options), images->references[t]));
      }
    }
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
  if (!ward) r["outliers_flagged"] = flagged;
  if (images && !ward) r["image"] = tally.json(tests, images->options.size_px);
  if (draws.size() == 1) {
    Json dirs = Json::array();
    for (const auto& c : draws[0].cells) dirs.push_back(direction_json(c));
    r["directions"] = dirs;
    if (!ward) {
      r["components"] = s.components;
      r["eta"] = s.eta;
      if (s.kernel_width > 0) r["kernel_width"] = s.kernel_width;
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
                                       const std::vector<TestMaterial>& tests, const ImageCheck* images) {
  const SliceGrams& g = data.grams;
  const auto& b = data.projections;
  std::vector<Json> out;
  for (int n : ns) {
    std::vector<int> slices;
    const NamedSetInfo* named = named_set(set);
    if (named && named->set == NamedSet::table2) {
      for (double td : table2_theta_d_rad(n)) slices.push_back(merl::lookup({0, td, 0}).theta_d);
      if (slices.empty()) throw InputError("--directions table2: Table 2 has sets for n = 1, 2, 5, not " + std::to_string(n));
    } else if (named && named->set == NamedSet::optimized) {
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
    ImageTally tally(tests.size());
    for (std::size_t t = 0; t < tests.size(); ++t) {
      const Eigen::Vector3d e = evaluate_slices(model, g, b[t], tests[t], slices, s);
      mean += e.sum();
      per[tests[t].name] = {e(0), e(1), e(2)};
      if (images) {
        const Reconstruction rec = reconstruction_from_coefficients(model, s, slice_coefficients(model, g, b[t], slices, s));
        const ReconstructedMaterial rm(tests[t].name, rec);
        tally.add(t, image_difference(render_sphere(rm, images->options), images->references[t]));
      }
    }
    mean /= 3.0 * tests.size();
    Json dirs = Json::array();
    for (int j : slices) dirs.push_back({{"theta_d_deg", j}});
    out.push_back({{"method", set}, {"mode", "sphere"}, {"n", n}, {"mean_mapped_rmse", mean}, {"per_material", per},
                   {"directions", dirs}, {"components", s.components}, {"eta", s.eta}});
    if (images) out.back()["image"] = tally.json(tests, images->options.size_px);
  }
  return out;
}

}  // namespace brdf::cli
