// The kernel-density prior's posterior (kernel_prior.h) against closed forms, and its use by `best`.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "base/rng.h"
#include "brdf/evaluation.h"
#include "brdf/kernel_prior.h"
#include "small_model.h"

using test::samples_of;
using test::small;

namespace {

Eigen::MatrixXd random_matrix(Eigen::Index r, Eigen::Index c, std::uint64_t seed) {
  brdf::Rng rng(seed);
  Eigen::MatrixXd a(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) a(i, j) = rng.uniform(-1, 1);
  return a;
}

}  // namespace

TEST_CASE("One kernel at the origin of width 1 is eq. 12 on all components", "[kernel]") {
  // 6 samples of 9 components factorise M itself, 20 go through Woodbury's K x K form (kernel_prior.cpp).
  const Eigen::Index n = GENERATE(6, 20), K = 9, m = 40;
  const Eigen::MatrixXd a = random_matrix(n, K, 1);
  const Eigen::VectorXd y = random_matrix(n, 1, 2).col(0);
  const double eta = 3.0;
  // m identical centres at 0: the mixture is the single Gaussian N(0, I / m).
  const Eigen::MatrixXd u = Eigen::MatrixXd::Zero(m, K);
  const brdf::KernelPosterior p = brdf::kernel_posterior(a, u, y, {}, 1.0, eta, true).at(0);
  const Eigen::MatrixXd normal = a.transpose() * a + eta * Eigen::MatrixXd::Identity(K, K);
  const Eigen::VectorXd ridge = normal.ldlt().solve(a.transpose() * y);
  CHECK((p.mean - ridge).norm() < 1e-10 * ridge.norm());
  // Posterior covariance: noise eta / m times the inverse normal matrix (Woodbury).
  const Eigen::MatrixXd cov = eta / m * normal.inverse();
  CHECK((p.cov - cov).norm() < 1e-10 * cov.norm());
  // Weights: with sample weights w, eq. 12 of the weighted normal equations.
  Eigen::VectorXd w(n);
  for (Eigen::Index i = 0; i < n; ++i) w(i) = std::array{0.5, 1.5, 1.0, 2.0, 0.25, 0.75}[static_cast<std::size_t>(i % 6)];
  const brdf::KernelPosterior pw = brdf::kernel_posterior(a, u, y, w, 1.0, eta, false).at(0);
  const Eigen::MatrixXd wn = a.transpose() * w.asDiagonal() * a + eta * Eigen::MatrixXd::Identity(K, K);
  const Eigen::VectorXd wridge = wn.ldlt().solve(a.transpose() * w.asDiagonal() * y);
  CHECK((pw.mean - wridge).norm() < 1e-10 * wridge.norm());
  CHECK(pw.cov.size() == 0);
  // Channels together: each column is the posterior of that column alone.
  Eigen::MatrixXd y2(n, 2), w2(n, 2);
  y2 << y, random_matrix(n, 1, 5);
  w2 << w, w.reverse();
  for (const bool weighted : {true, false}) {
    const Eigen::MatrixXd none;
    const auto both = brdf::kernel_posterior(a, u, y2, weighted ? w2 : none, 1.0, eta, true);
    REQUIRE(both.size() == 2);
    for (int c = 0; c < 2; ++c) {
      const Eigen::MatrixXd wc = weighted ? Eigen::MatrixXd(w2.col(c)) : none;
      const brdf::KernelPosterior one = brdf::kernel_posterior(a, u, y2.col(c), wc, 1.0, eta, true).at(0);
      CHECK((both[c].mean - one.mean).norm() <= 1e-12 * one.mean.norm());
      CHECK((both[c].cov - one.cov).norm() <= 1e-12 * one.cov.norm());
    }
  }
}

TEST_CASE("Samples of one training material pick out its kernel", "[kernel]") {
  const Eigen::Index n = GENERATE(5, 8), K = 5, m = 30;
  const Eigen::MatrixXd a = random_matrix(n, K, 3);
  const Eigen::MatrixXd u = 4.0 * random_matrix(m, K, 4);  // well separated centres
  const Eigen::VectorXd target = u.row(17).transpose();
  const Eigen::VectorXd y = a * target;
  const brdf::KernelPosterior p = brdf::kernel_posterior(a, u, y, {}, 0.3, 0.01, true).at(0);
  CHECK((p.mean - target).norm() < 1e-2 * target.norm());
  // The mixture's covariance is symmetric and positive semi-definite.
  CHECK((p.cov - p.cov.transpose()).norm() < 1e-12 * p.cov.norm());
  CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(p.cov).eigenvalues().minCoeff() > -1e-12);
  CHECK_THROWS_AS(brdf::kernel_posterior(a, u, y, {}, 0.0, 1.0, false), std::logic_error);
  CHECK_THROWS_AS(brdf::kernel_posterior(a, u.leftCols(K - 1), y, {}, 1.0, 1.0, false), std::logic_error);
}

TEST_CASE("best reconstructs with the kernel prior, and a replay can hold its own material out", "[kernel]") {
  const auto& model = small().model;
  const auto& mats = small().mats;
  const auto samples = samples_of(mats[3], 12, 5);
  brdf::ReconstructionOptions o;
  const brdf::Reconstruction r = brdf::reconstruct(model, samples, o);
  CHECK(r.settings().kernel_width == 1.0);
  CHECK(r.settings().components == model.components());
  CHECK(r.coefficients().rows() == model.components());
  const auto t = brdf::prepare_test_materials(model, std::vector<const brdf::Material*>{&mats[3]});
  const double kernel = brdf::mapped_rmse(model, t[0], r.coefficients()).mean();
  // A training material, sampled: its own kernel is in the prior, so the kernel prior beats eq. 12.
  o.kernel_width = 0;
  const brdf::Reconstruction ridge = brdf::reconstruct(model, samples, o);
  const double eq12 = brdf::mapped_rmse(model, t[0], ridge.coefficients()).mean();
  CHECK(kernel < eq12);
  // Held out of the prior, it is no longer recovered that well.
  o.kernel_width = 1.0;
  o.exclude_material = 3;
  const brdf::Reconstruction held = brdf::reconstruct(model, samples, o);
  CHECK(held.settings().kernel_exclude_material == 3);
  CHECK(brdf::mapped_rmse(model, t[0], held.coefficients()).mean() > kernel);
  // Uncertainty is available and finite.
  const brdf::Rgb s = r.mapped_sigma(samples[0].direction);
  for (double v : s) CHECK((std::isfinite(v) && v >= 0));
}
