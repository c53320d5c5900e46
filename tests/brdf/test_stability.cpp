// Numerical stability of the reconstruction: every case gives a documented result or a clear error,
// never NaN output or a crash.
#include <catch2/catch.hpp>

#include <cmath>

#include "base/error.h"
#include "brdf/evaluation.h"
#include "small_model.h"

using test::samples_of;
using test::small;

namespace {

void require_finite_nonnegative(const brdf::Reconstruction& r) {
  REQUIRE(r.coefficients().allFinite());
  brdf::Rng rng(77);
  for (int i = 0; i < 500; ++i) {
    const brdf::HalfDiff hd{rng.uniform(0, 1.5), rng.uniform(0, 1.5), rng.uniform(0, 3.14)};
    for (double v : r.eval(hd)) {
      REQUIRE(std::isfinite(v));
      REQUIRE(v >= 0.0);
    }
  }
}

// The material mapped onto the model's cells, once: the error of each reconstruction is measured on it.
brdf::TestMaterial prepared(const brdf::Material& m) {
  const brdf::Material* p = &m;
  return std::move(brdf::prepare_test_materials(small().model, std::span<const brdf::Material* const>(&p, 1)).front());
}

double error_of(const std::vector<brdf::Sample>& s, const brdf::TestMaterial& truth, const brdf::ReconstructionOptions& o) {
  const auto r = brdf::reconstruct(small().model, s, o);
  return brdf::mapped_rmse(small().model, truth, r.coefficients()).mean();
}

}  // namespace

TEST_CASE("Duplicate and near-duplicate directions", "[stability]") {
  auto s = samples_of(small().mats[2], 6, 3);
  s.push_back(s[0]);
  s.push_back(s[0]);
  auto near = s[1];
  near.direction.theta_d_rad += 1e-9;
  s.push_back(near);
  for (auto p : {brdf::Pipeline::paper, brdf::Pipeline::best}) require_finite_nonnegative(brdf::reconstruct(small().model, s, {p, {}, {}}));
}

TEST_CASE("More samples than components, and more components than samples", "[stability]") {
  const int K = small().model.components();
  const auto many = samples_of(small().mats[4], K + 15, 8);
  require_finite_nonnegative(brdf::reconstruct(small().model, many, {brdf::Pipeline::paper, {}, {}}));
  const auto few = samples_of(small().mats[4], 3, 8);
  require_finite_nonnegative(brdf::reconstruct(small().model, few, {brdf::Pipeline::best, K, 1e-3}));
}

TEST_CASE("eta towards 0 stays finite", "[stability]") {
  const auto s = samples_of(small().mats[6], 5, 4);
  for (double eta : {1e-3, 1e-8, 1e-14})
    require_finite_nonnegative(brdf::reconstruct(small().model, s, {brdf::Pipeline::best, small().model.components(), eta}));
}

TEST_CASE("Saturated, zero and tiny samples", "[stability]") {
  auto s = samples_of(small().mats[1], 8, 6);
  s[0].rgb = {1e9, 1e9, 1e9};
  s[1].rgb = {0, 0, 0};
  s[2].rgb = {1e-300, 1e-300, 1e-300};
  require_finite_nonnegative(brdf::reconstruct(small().model, s, {}));
}

TEST_CASE("The float and double evaluation paths agree", "[stability]") {
  const auto& model = small().model;
  const auto r = brdf::reconstruct(model, samples_of(small().mats[7], 12, 2), {});
  for (std::size_t row = 0; row < model.cell_count(); row += 7777) {
    const auto m = r.mapped(brdf::merl::cell_angles(brdf::merl::cell_of(model.cells()[row])));
    for (int c = 0; c < 3; ++c) REQUIRE(m[c] == Approx(r.mapped_at_row(row, c)).margin(1e-4));
  }
}

TEST_CASE("Multiplicative noise degrades the error gracefully and monotonically", "[stability]") {
  const auto& mat = small().mats[5];
  const auto clean = samples_of(mat, 20, 12);
  const auto truth = prepared(mat);
  std::vector<double> err;
  for (double level : {0.0, 0.01, 0.05, 0.10}) {
    double sum = 0;
    // The expected error rises with the noise, but one draw of noise can cancel part of the clean
    // reconstruction's own error: the cross term 2 e0 . L n is first order in the noise, the rise
    // second order. Antithetic pairs (n and -n, the same draw) cancel the cross term, so the mean over
    // 8 pairs follows the expectation (for a linear estimate it is then convex and even in the level).
    for (std::uint64_t seed = 1; seed <= 8; ++seed)
      for (const double sign : {1.0, -1.0}) {
        brdf::Rng rng(seed);
        auto s = clean;
        for (auto& x : s)
          for (double& v : x.rgb) v *= std::max(1 + sign * level * brdf::standard_normal(rng), 0.0);
        sum += error_of(s, truth, {brdf::Pipeline::best, 12, 0.1});
      }
    err.push_back(sum / 16);
  }
  CAPTURE(err[0], err[1], err[2], err[3]);
  for (std::size_t i = 1; i < err.size(); ++i) CHECK(err[i] >= err[i - 1]);
  CHECK(err[3] < err[0] + 0.5);  // graceful: 10 % noise adds well under half a unit of mapped RMSE
}
