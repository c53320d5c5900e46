#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <set>

#include "base/units.h"
#include "base/rng.h"

#include "base/error.h"
#include "brdf/analytic/generator.h"
#include "brdf/analytic/samples.h"
#include "brdf/directions.h"
#include "brdf/evaluation.h"
#include "brdf/grid_material.h"
#include "brdf/image_difference.h"
#include "brdf/model_file.h"
#include "brdf/reconstruction.h"
#include "brdf/training.h"
#include "small_model.h"
#include "shared_data.h"

namespace merl = brdf::merl;
using test::small;
using test::samples_of;

namespace {

brdf::HalfDiff deg(double h, double d, double p) { return {h * brdf::kRadPerDeg, d * brdf::kRadPerDeg, p * brdf::kRadPerDeg}; }

}  // namespace

TEST_CASE("Rows are interpolated between bin starts", "[reconstruction]") {
  const auto& m = small().model;
  const merl::Cell c{20, 30, 40};
  const auto at = brdf::blend_rows(m, merl::cell_angles(c));
  REQUIRE(at);
  CHECK(at->count == 1);
  CHECK(at->rows[0] == m.row_of_cell(merl::linear_index(c)));
  auto mid = merl::cell_angles(c);
  mid.theta_d_rad += 0.5 * brdf::kRadPerDeg;
  const auto b = brdf::blend_rows(m, mid);
  REQUIRE(b);
  REQUIRE(b->count == 2);
  CHECK(b->weights[0] == Approx(0.5));
  CHECK(b->rows[1] == m.row_of_cell(merl::linear_index({20, 31, 40})));
  // phi_d just below 180 deg blends cell 179 with cell 0 (reciprocity).
  const auto w = brdf::blend_rows(m, deg(10, 20, 179.75));  // theta_h 10 deg is the start of bin 30
  REQUIRE(w);
  REQUIRE(w->count == 2);
  CHECK(w->rows[0] == m.row_of_cell(merl::linear_index({30, 20, 179})));
  CHECK(w->weights[0] == Approx(0.25));
  CHECK(w->rows[1] == m.row_of_cell(merl::linear_index({30, 20, 0})));
}

TEST_CASE("A training material sampled densely is recovered, lazy and full evaluation agree", "[reconstruction]") {
  const auto& m = small().model;
  const auto& mat = small().mats[3];
  const auto samples = samples_of(mat, 80, 5);
  const auto r = brdf::reconstruct(m, samples, {brdf::Pipeline::best, m.components(), 1e-4});
  CHECK(r.settings().components == m.components());
  const brdf::Material* ptr = &mat;
  const auto t = brdf::prepare_test_materials(m, std::span<const brdf::Material* const>(&ptr, 1));
  const Eigen::Vector3d err = brdf::mapped_rmse(m, t[0], r.coefficients());
  CAPTURE(err.transpose());
  CHECK(err.maxCoeff() < 0.05);  // interpolated rows vs exact values: small, not zero
  const auto table = r.to_merl_table();
  for (std::size_t row = 0; row < m.cell_count(); row += 4999) {
    const std::size_t cell = m.cells()[row];
    const auto v = r.eval(merl::cell_angles(merl::cell_of(cell)));
    for (int c = 0; c < 3; ++c) {
      REQUIRE(v[c] >= 0.0);
      REQUIRE(table.fr(c, cell) == Approx(v[c]).epsilon(1e-4).margin(1e-7));
    }
  }
  CHECK(table.raw_at(0, merl::linear_index({89, 89, 0})) == -1.0);  // below the horizon
  // Its albedo at normal incidence matches the analytic truth.
  const brdf::analytic::AnalyticMaterial& truth = mat;
  brdf::Rgb want{0, 0, 0};
  const Eigen::Vector3d wi(0, 0, 1);
  for (int i = 0; i < 90; ++i)
    for (int j = 0; j < 180; ++j) {
      const double th = (i + 0.5) * std::numbers::pi / 180, ph = (j + 0.5) * std::numbers::pi / 90;
      const auto f = truth.eval_vectors(wi, {std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)});
      for (int c = 0; c < 3; ++c) want[c] += f[c] * std::cos(th) * std::sin(th) * (std::numbers::pi / 180) * (std::numbers::pi / 90);
    }
  const auto got = r.albedo(0.0);
  for (int c = 0; c < 3; ++c) CHECK(got[c] == Approx(want[c]).epsilon(0.05));
}

TEST_CASE("The projection onto all components is the reconstruction projection_rmse measures", "[reconstruction]") {
  const auto& m = small().model;
  const auto outside = brdf::analytic::generate_materials(12, 77);
  const brdf::Material* mats[] = {&small().mats[3], &outside[11]};  // in the training set, and not
  const auto t = brdf::prepare_test_materials(m, mats);
  for (int i = 0; i < 2; ++i) {
    CAPTURE(i);
    const auto r = brdf::projection_reconstruction(m, t[i]);
    CHECK(r.settings().components == m.components());
    const Eigen::Vector3d got = brdf::mapped_rmse_explicit(m, t[i], r), want = brdf::projection_rmse(m, t[i]);
    for (int c = 0; c < 3; ++c) CHECK(got[c] == Approx(want[c]).epsilon(1e-3).margin(1e-4));  // Q is float32
    // Fewer components come no closer: the projection cut to its first 5 is worse.
    Eigen::MatrixXd five = r.coefficients();
    five.bottomRows(m.components() - 5).setZero();
    CHECK(brdf::mapped_rmse(m, t[i], five).sum() > got.sum());
  }
  CHECK(brdf::projection_rmse(m, t[0]).maxCoeff() < 1e-3);  // a training material lies in the span
  CHECK(brdf::projection_rmse(m, t[1]).maxCoeff() > 0.01);
  // Its rendering matches the training material's up to the grid's interpolation.
  const auto projected = brdf::projection_reconstruction(m, t[0]);
  const auto d = brdf::sphere_image_difference(brdf::ReconstructedMaterial("p", projected), small().mats[3],
                                               brdf::RenderOptions{48, 2.0});
  CHECK(d.mean_levels < 1.0);
}

TEST_CASE("A material on the grid is its values at the bin starts, blended, and loses the fall at the rim", "[reconstruction]") {
  const auto& m = small().model;
  const auto lacquer = *brdf::analytic::reference_sample("orange-lacquer");
  const brdf::GridBlendedMaterial grid(m, lacquer);
  CHECK(grid.name() == "sample-orange-lacquer (grid)");
  // At a bin start, the material's own value there.
  const merl::Cell cell{40, 30, 70};
  const auto at = grid.eval(merl::cell_angles(cell)), want = lacquer.eval(merl::cell_angles(cell));
  for (int c = 0; c < 3; ++c) CHECK(at[c] == Approx(want[c]).epsilon(1e-12));
  // Between bin starts, within the corners' range.
  const auto mid = grid.eval(deg(20.0, 30.5, 70.5));
  const auto lo = lacquer.eval(merl::cell_angles({merl::lookup(deg(20.0, 30.5, 70.5)).theta_h, 30, 70}));
  CHECK(mid[0] > 0);
  CHECK(mid[0] == Approx(lo[0]).epsilon(0.2));
  // A Lambertian material renders the same; the lacquer, whose f falls faster near the horizon than
  // the grid resolves, does not at the rim.
  const brdf::analytic::AnalyticMaterial matte("matte", {brdf::analytic::Lambertian{{0.5, 0.4, 0.3}}});
  const brdf::RenderOptions ro{256, 2.0};
  CHECK(brdf::sphere_image_difference(brdf::GridBlendedMaterial(m, matte), matte, ro).max_levels <= 1);
  const auto d = brdf::sphere_image_difference(grid, lacquer, ro);
  CHECK(d.max_levels > 8);
  CHECK(d.mean_levels < 0.5);
}

TEST_CASE("Bad samples are rejected with the sample named", "[reconstruction]") {
  const auto& m = small().model;
  auto s = samples_of(small().mats[0], 5, 9);
  auto expect = [&](std::vector<brdf::Sample> v, const std::string& what) {
    try {
      brdf::reconstruct(m, v, {});
      FAIL("accepted: " << what);
    } catch (const brdf::InputError& e) {
      CAPTURE(e.what());
      CHECK(std::string(e.what()).find(what) != std::string::npos);
    }
  };
  auto v = s;
  v[2].direction = deg(80, 80, 0);
  expect(v, "sample 2");
  expect(v, "below the horizon");
  v = s;
  v[1].rgb[1] = std::nan("");
  expect(v, "sample 1");
  v = s;
  v[4].rgb[0] = -0.1;
  expect(v, "rgb[0]");
  v = s;
  for (auto& x : v) x.sigma = brdf::Rgb{0.1, 0.1, 0.1};
  v[3].sigma = brdf::Rgb{0.1, 0.0, 0.1};
  expect(v, "sigma[1]");
  v = s;
  v[0].sigma = brdf::Rgb{0.1, 0.1, 0.1};
  expect(v, "either every sample");
  expect({}, "no samples");
  v = s;
  v[0].direction.theta_h_rad = std::numeric_limits<double>::infinity();
  expect(v, "non-finite direction");
}

TEST_CASE("Per-sample sigmas weight the fit, uncertainty is reported", "[reconstruction]") {
  const auto& m = small().model;
  auto s = samples_of(small().mats[5], 12, 13);
  s[0].rgb = {s[0].rgb[0] * 3, s[0].rgb[1] * 3, s[0].rgb[2] * 3};  // an outlier
  auto weighted = s;
  // The same relative uncertainty for the others (equal weights once mapped), ...
  for (auto& x : weighted) x.sigma = brdf::Rgb{1e-3 * x.rgb[0], 1e-3 * x.rgb[1], 1e-3 * x.rgb[2]};
  weighted[0].sigma = brdf::Rgb{100, 100, 100};  // ... the outlier declared unreliable
  brdf::ReconstructionOptions o{brdf::Pipeline::best, 8, 0.01};
  o.reject_outliers = false;  // the weighting alone, every sample kept
  const auto plain = brdf::reconstruct(m, s, o);
  const auto w = brdf::reconstruct(m, weighted, o);
  // Declared unreliable, the outlier is fitted less closely, and the others more closely.
  CHECK(std::abs(w.residuals()(0, 0)) > std::abs(plain.residuals()(0, 0)));
  REQUIRE(plain.residuals().rows() == 12);
  REQUIRE(w.residuals().rows() == 12);
  CHECK(w.residuals().bottomRows(11).norm() < plain.residuals().bottomRows(11).norm());
  const auto sig = plain.mapped_sigma(s[3].direction);
  for (double v : sig) {
    CHECK(std::isfinite(v));
    CHECK(v > 0.0);
  }
}

TEST_CASE("Noise far below the model's misfit weights the samples nearly equally", "[reconstruction]") {
  // A material outside the model: its misfit (tau = 0.1 mapped) dwarfs noise of 0.001 % to 1 %, so
  // weighting by the noise alone would let the quietest half decide the fit.
  const auto& m = small().model;
  const auto lacquer = *brdf::analytic::reference_sample("orange-lacquer");
  auto s = samples_of(lacquer, 20, 17);
  auto noisy = s;
  for (std::size_t i = 0; i < noisy.size(); ++i) {
    const double rel = i % 2 ? 1e-2 : 1e-5;
    noisy[i].sigma = brdf::Rgb{rel * s[i].rgb[0] + 1e-9, rel * s[i].rgb[1] + 1e-9, rel * s[i].rgb[2] + 1e-9};
  }
  brdf::ReconstructionOptions o{brdf::Pipeline::best, 8, 1.0};
  o.reject_outliers = false;
  const auto plain = brdf::reconstruct(m, s, o);
  const auto w = brdf::reconstruct(m, noisy, o);
  brdf::ReconstructionOptions o0 = o;
  o0.misfit_sigma = 0;
  const auto w0 = brdf::reconstruct(m, noisy, o0);
  const double d = (w.coefficients() - plain.coefficients()).norm();
  const double d0 = (w0.coefficients() - plain.coefficients()).norm();
  CAPTURE(d, d0, plain.coefficients().norm());
  CHECK(d < 0.01 * plain.coefficients().norm());
  CHECK(d0 > 10 * d);
  // sample_variance() is the noise alone, whatever tau: the QC posterior adds its own model term.
  REQUIRE(w.sample_variance());
  REQUIRE(w0.sample_variance());
  CHECK((*w.sample_variance() - *w0.sample_variance()).norm() <= 1e-12 * w0.sample_variance()->norm());
  CHECK((*w.sample_variance())(1, 1) > 1e5 * (*w.sample_variance())(0, 1));
}

TEST_CASE("The optimiser keeps to the mask", "[directions]") {
  const auto& m = small().model;
  std::vector<std::uint8_t> mask(merl::kCells, 0);
  for (std::size_t l = 0; l < merl::kCells; ++l) mask[l] = merl::cell_of(l).phi_d == 90 ? 1 : 0;  // one plane
  brdf::OptimizerOptions o;
  o.n = 6;
  o.restarts = 3;
  o.mask = &mask;
  for (auto obj : {brdf::Objective::condition_number, brdf::Objective::replay}) {
    o.objective = obj;
    const auto s = brdf::optimize_directions(m, o);
    REQUIRE(s.rows.size() == 6);
    for (auto r : s.rows) CHECK(merl::cell_of(m.cells()[r]).phi_d == 90);
    std::set<std::int32_t> distinct(s.rows.begin(), s.rows.end());
    CHECK(distinct.size() == 6);  // never merged
  }
  std::vector<std::uint8_t> tiny(merl::kCells, 0);
  tiny[merl::linear_index({10, 10, 10})] = 1;
  o.mask = &tiny;
  CHECK_THROWS_AS(brdf::optimize_directions(m, o), brdf::InputError);
  std::vector<std::uint8_t> wrong(100, 1);
  o.mask = &wrong;
  CHECK_THROWS_AS(brdf::optimize_directions(m, o), brdf::InputError);
}
