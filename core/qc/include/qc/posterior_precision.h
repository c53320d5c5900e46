#pragma once
// P^-1 X for the posterior precision of qc/prediction.h,
//   P = Lambda + B^T B,   B = blockdiag_c(D_c^-1/2 A)   (3n x 3K; A the samples' n x K rows of Q,
//   D_c^-1 the channel's inverse noise variances, Lambda the prior precision, index c K + j).
// Lambda couples only the three channels of one component, so it is inverted as K 3 x 3 blocks (the
// prior covariances S_j), and with 3n < 3K the Woodbury identity
//   P^-1 = Lambda^-1 - Lambda^-1 B^T C^-1 B Lambda^-1,   C = I_3n + B Lambda^-1 B^T
// costs O(K n^2 + n^3) instead of factorising the 3K x 3K P (1,167 x 1,167 for the built-in model,
// twice per QC assessment). With n >= K, P itself is factorised (Cholesky).
#include <optional>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace brdf::qc {

class PosteriorPrecision {
 public:
  // `lambda` 3K x 3K (its only non-zero entries in the 3 x 3 blocks of each component), `a` n x K,
  // `d_inv` n x 3 (positive).
  PosteriorPrecision(const Eigen::MatrixXd& lambda, const Eigen::MatrixXd& a, const Eigen::MatrixXd& d_inv);

  // P^-1 x, x with 3K rows.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& x) const;
  bool woodbury() const { return !direct_; }

 private:
  Eigen::MatrixXd prior_solve(const Eigen::MatrixXd& x) const;  // Lambda^-1 x
  Eigen::MatrixXd times_b(const Eigen::MatrixXd& y) const;      // B y

  Eigen::Index k_, n_;
  Eigen::MatrixXd a_, sqrt_d_inv_, lb_;  // lb_ = Lambda^-1 B^T
  std::vector<Eigen::Matrix3d> prior_cov_;
  Eigen::LLT<Eigen::MatrixXd> c_;
  std::optional<Eigen::LLT<Eigen::MatrixXd>> direct_;
};

}  // namespace brdf::qc
