#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include <Eigen/SVD>

#include "base/rng.h"
#include "brdf/median.h"
#include "brdf/pca.h"

TEST_CASE("Selection median equals the sorted median, odd and even counts", "[median]") {
  brdf::Rng rng(2);
  for (std::size_t n : {1u, 2u, 3u, 4u, 7u, 10u, 270u, 300u, 301u}) {
    for (int rep = 0; rep < 20; ++rep) {
      std::vector<float> v(n);
      for (auto& x : v) x = static_cast<float>(rng.uniform(-5, 5));
      if (rep % 3 == 0 && n > 2) v[1] = v[0];  // ties
      std::vector<float> s = v;
      std::sort(s.begin(), s.end());
      const float want = n % 2 ? s[n / 2] : static_cast<float>((double(s[n / 2 - 1]) + s[n / 2]) / 2.0);
      REQUIRE(brdf::median_inplace(v.data(), n) == want);
    }
  }
}

TEST_CASE("Gram-matrix PCA equals a dense SVD of the centred matrix", "[pca]") {
  brdf::Rng rng(4);
  const Eigen::Index p = 3000, m = 12;
  brdf::RowMatrixXf x(p, m);
  // Low-rank structure plus noise, so the spectrum is spread.
  for (Eigen::Index r = 0; r < p; ++r)
    for (Eigen::Index j = 0; j < m; ++j)
      x(r, j) = static_cast<float>(std::sin(0.01 * r * (j + 1)) * (10.0 / (j + 1)) + rng.uniform(-0.1, 0.1));
  const Eigen::RowVectorXf mu = x.colwise().mean().eval();  // per-observation mean is not the model's mean:
  (void)mu;
  const Eigen::VectorXf cell_mean = x.rowwise().mean();
  brdf::RowMatrixXf a = x.colwise() - cell_mean;  // centred over observations, per cell
  const auto r = brdf::pca_scaled_components(a, 0);
  REQUIRE(r.sigma.size() == m - 1);  // the null component is dropped

  const Eigen::MatrixXd ad = a.cast<double>();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(ad.transpose(), Eigen::ComputeThinU | Eigen::ComputeThinV);  // (X - mu) = U S V^T
  for (Eigen::Index i = 0; i < m - 1; ++i) {
    CHECK(r.sigma(i) == Approx(svd.singularValues()(i)).epsilon(1e-4));
    // Q = V S up to sign.
    const Eigen::VectorXd q_ref = svd.matrixV().col(i) * svd.singularValues()(i);
    const Eigen::VectorXd q = r.q().col(i).cast<double>();
    const double sign = q.dot(q_ref) >= 0 ? 1.0 : -1.0;
    CHECK((q - sign * q_ref).norm() <= 1e-3 * q_ref.norm());
    CHECK(q.norm() == Approx(r.sigma(i)).epsilon(1e-4));  // component scaling: |Q_i| = sigma_i
  }
  CHECK(svd.singularValues()(m - 1) < 1e-3 * svd.singularValues()(0));
  // Columns of Q are orthogonal.
  const Eigen::MatrixXd qtq = r.q().cast<double>().transpose() * r.q().cast<double>();
  for (Eigen::Index i = 0; i < qtq.rows(); ++i)
    for (Eigen::Index j = 0; j < i; ++j) CHECK(std::abs(qtq(i, j)) < 1e-4 * r.sigma(0) * r.sigma(0));
}

TEST_CASE("PCA drops duplicate observations and honours max_components", "[pca]") {
  brdf::Rng rng(9);
  brdf::RowMatrixXf a(500, 6);
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    for (Eigen::Index j = 0; j < 4; ++j) a(r, j) = static_cast<float>(rng.uniform(-1, 1));
    a(r, 4) = a(r, 0);
    a(r, 5) = a(r, 1);
  }
  const Eigen::VectorXf mean = a.rowwise().mean();
  a = (a.colwise() - mean).eval();
  const auto r = brdf::pca_scaled_components(a, 0);
  CHECK(r.sigma.size() == 3);  // rank 4 data, minus the mean: 3 non-null components
  CHECK(r.sigma.minCoeff() > 1.0);
  const auto r2 = brdf::pca_scaled_components(a, 2);
  CHECK(r2.sigma.size() == 2);
  CHECK(r2.sigma(0) == r.sigma(0));
  // Deterministic: the same input gives the same bits.
  const auto r3 = brdf::pca_scaled_components(a, 0);
  CHECK((r3.q() - r.q()).cwiseAbs().maxCoeff() == 0.0f);
}
