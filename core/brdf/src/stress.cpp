#include "brdf/stress.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include "base/error.h"
#include "base/rng.h"
#include "base/units.h"
#include "brdf/mapping.h"

namespace brdf {
namespace {

// f_r of training observation j at a model row.
Rgb replay_value(const Model& m, int j, std::size_t row) {
  const auto u = m.u();
  double x = m.mean()[row];
  const float* q = m.q_row(row);
  for (int i = 0; i < m.components(); ++i) x += q[i] * u(j, i);
  const double f = unmap_log_relative(x, m.reference()[row], m.cos_weight()[row], m.mapping().eps);
  return {f, f, f};  // grey: one observation per channel
}

// Exact full-volume mapped RMSE of coefficients c (k) against observation j.
double replay_error(const Model& m, int j, const Eigen::VectorXd& c) {
  const auto u = m.u();
  double e = 0;
  for (int i = 0; i < m.components(); ++i) {
    const double ci = i < c.size() ? c(i) : 0.0;
    e += std::pow(m.sigma()[static_cast<std::size_t>(i)] * (ci - u(j, i)), 2);
  }
  return std::sqrt(e / static_cast<double>(m.cell_count()));
}

// n distinct random rows whose light and view stand above 3 deg of the horizon.
std::vector<std::size_t> random_rows(const Model& model, int n, Rng& rng) {
  std::vector<std::size_t> rows;
  while (static_cast<int>(rows.size()) < n) {
    const std::size_t r = rng.below(model.cell_count());
    const CosPair cp = normal_cosines(merl::cell_angles(merl::cell_of(model.cells()[r])));
    if (cp.cos_light > 0.05 && cp.cos_view > 0.05 && std::find(rows.begin(), rows.end(), r) == rows.end()) rows.push_back(r);
  }
  return rows;
}

// The n rows of the smallest Q norm (least informative cells).
std::vector<std::size_t> weakest_rows(const Model& model, int n) {
  std::vector<std::size_t> weak(model.cell_count());
  for (std::size_t r = 0; r < weak.size(); ++r) weak[r] = r;
  std::partial_sort(weak.begin(), weak.begin() + n, weak.end(), [&](std::size_t a, std::size_t b) {
    return Eigen::Map<const Eigen::VectorXf>(model.q_row(a), model.components()).squaredNorm() <
           Eigen::Map<const Eigen::VectorXf>(model.q_row(b), model.components()).squaredNorm();
  });
  weak.resize(static_cast<std::size_t>(n));
  return weak;
}

using Mutator = std::function<void(std::vector<Sample>&, Rng&)>;
struct Spec {
  std::string name, expect;
  std::vector<std::size_t> at;
  Mutator mutate;
  ReconstructionOptions opt;
};

Mutator noise(double level) {
  return [level](std::vector<Sample>& s, Rng& r) {
    for (auto& x : s)
      for (double& v : x.rgb) {
        const double g = std::sqrt(-2 * std::log(1 - r.uniform())) * std::cos(2 * std::numbers::pi * r.uniform());
        v *= std::max(1 + level * g, 0.0);
      }
  };
}

std::vector<Spec> stress_specs(const Model& model, int n, Rng& rng, const ReconstructionOptions& o) {
  const std::vector<std::size_t> rows = random_rows(model, n, rng);
  const std::vector<std::size_t> weak = weakest_rows(model, n);
  std::vector<std::size_t> many = rows;
  while (static_cast<int>(many.size()) < model.components() + 10) many.push_back(rng.below(model.cell_count()));
  std::vector<std::size_t> twice = rows;
  twice.insert(twice.end(), rows.begin(), rows.end());
  ReconstructionOptions tiny_eta = o;
  tiny_eta.eta = 1e-14;
  tiny_eta.components = model.components();
  return {
      {"baseline", "finite", rows, {}, o},
      {"duplicate directions (each sample twice)", "finite", twice, {}, o},
      {"near-duplicates (direction + 1e-9 rad)", "finite", rows,
       [](std::vector<Sample>& s, Rng&) { auto c = s; for (auto& x : c) x.direction.theta_d_rad += 1e-9; s.insert(s.end(), c.begin(), c.end()); }, o},
      {"more samples than components", "finite", many, {}, o},
      {"eta -> 0 (1e-14), all components", "finite", rows, {}, tiny_eta},
      {"rows of Q with the smallest norms", "finite", weak, {}, o},
      {"1 % multiplicative noise", "finite", rows, noise(0.01), o},
      {"5 % multiplicative noise", "finite", rows, noise(0.05), o},
      {"10 % multiplicative noise", "finite", rows, noise(0.10), o},
      {"a saturated sample (x 1e6)", "finite", rows, [](std::vector<Sample>& s, Rng&) { for (double& v : s[0].rgb) v *= 1e6; }, o},
      {"a zero sample", "finite", rows, [](std::vector<Sample>& s, Rng&) { s[0].rgb = {0, 0, 0}; }, o},
      {"a NaN sample", "error", rows, [](std::vector<Sample>& s, Rng&) { s[1].rgb[0] = std::nan(""); }, o},
      {"a sample below the horizon", "error", rows,
       [](std::vector<Sample>& s, Rng&) { s[0].direction = {deg_to_rad(80), deg_to_rad(80), 0}; }, o},
  };
}

// One case replayed on the first `observations` training observations.
StressCase run_case(const Model& model, const Spec& sp, int observations, std::uint64_t seed) {
  StressCase c;
  c.name = sp.name;
  c.expect = sp.expect;
  double sum = 0;
  bool finite = true;
  for (int j = 0; j < observations && c.detail.empty(); ++j) {
    std::vector<Sample> s;
    for (std::size_t r : sp.at) s.push_back({merl::cell_angles(merl::cell_of(model.cells()[r])), replay_value(model, j, r), {}});
    Rng nr(seed * 31 + static_cast<std::uint64_t>(j));
    if (sp.mutate) sp.mutate(s, nr);
    try {
      ReconstructionOptions opt = sp.opt;
      opt.exclude_material = j / 3;  // held out of the kernel prior: the replay is of a material it lacks
      const Reconstruction r = reconstruct(model, s, opt);
      const double e = replay_error(model, j, r.coefficients().col(0));
      finite &= std::isfinite(e) && r.coefficients().allFinite();
      sum += e;
    } catch (const InputError& e) {
      c.detail = e.what();
    }
  }
  if (sp.expect == "error") {
    c.ok = !c.detail.empty();
  } else {
    c.ok = c.detail.empty() && finite;
    c.mapped_rmse = sum / observations;
  }
  return c;
}

}  // namespace

std::vector<StressCase> run_stress(const Model& model, int n, int observations, std::uint64_t seed,
                                   const ReconstructionOptions& o) {
  if (n < 2) throw InputError("stress: n must be >= 2, got " + std::to_string(n));
  observations = std::clamp(observations, 1, model.observations());
  Rng rng(seed);
  std::vector<StressCase> out;
  for (const Spec& sp : stress_specs(model, n, rng, o)) out.push_back(run_case(model, sp, observations, seed));
  return out;
}

}  // namespace brdf
