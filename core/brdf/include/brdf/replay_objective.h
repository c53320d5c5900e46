#pragma once
// The expected reconstruction error over the training observations, as a design criterion for sampling
// directions (closer to the error itself than the condition number of Sec. 4).
//
// Training observation j is x_j = mu + Q u_j (u_j the j-th row of U, orthonormal columns). Measured at
// rows A (n x K rows of Q) it gives y = A u_j; ridge regression with k components and eta gives
//   c = A_k^T G^-1 A u_j,  G = A_k A_k^T + eta I   (the dual form of eq. 12),
// and its full-volume error is ||S_k (c - P_k u_j)||^2 + sum_{i>=k} sigma_i^2 u_ji^2. Averaged over j,
// with U^T U = I, this is exactly
//   E = [ tr(G^-1 B1 G^-1 B2) - 2 tr(G^-1 B1) + sum_i sigma_i^2 ] / (m p),
//   B1 = A_k S_k^2 A_k^T,  B2 = A A^T   (n x n),
// so one evaluation costs O(n^2 K + n^3), independent of the number of cells and observations.
#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "brdf/model_file.h"
#include "brdf/reconstruction.h"

namespace brdf {

// Mean squared mapped error (per cell, per observation) of reconstructing the training observations
// from their values at `rows` (model rows) with settings s.
double replay_objective(const Model& model, std::span<const std::int32_t> rows, const RidgeSettings& s);

// replay_objective(base + {row}) for many candidate rows against one fixed base of m rows, in
// O(m (K + k) + m^2) per candidate instead of O(m^2 K + m^3). G, B1 and B2 of the bordered set are the
// base's blocks plus one row and column; with H0 = G0^-1 the block inverse is
//   G^-1 = [[H0, 0], [0, 0]] + w w^T / s,  w = [H0 g; -1],  s = gamma - g^T H0 g  (>= eta > 0),
// so tr(G^-1 B1) and tr(G^-1 B1 G^-1 B2) are the base's traces plus rank-one terms. k (s.components,
// capped at K) is the bordered set's; the base uses the same k columns. Equal to the direct form to
// rounding (tests/brdf/test_replay_border.cpp).
class ReplayBorder {
 public:
  ReplayBorder(const Model& model, std::span<const std::int32_t> base, const RidgeSettings& s);
  double with(std::int32_t row) const;

 private:
  const Model& model_;
  Eigen::Index k_ = 0;
  double eta_ = 0, sigma2_sum_ = 0, scale_ = 0;
  Eigen::VectorXd sigma2_;   // sigma_i^2, first k
  Eigen::MatrixXd a_;        // base rows of Q, m x K
  Eigen::MatrixXd a_s2_;     // A_k S_k^2, m x k
  Eigen::MatrixXd h0_, b1_, b2_;
  double t1_ = 0, t2_ = 0;   // tr(H0 B1_0), tr(H0 B1_0 H0 B2_0)
};

}  // namespace brdf
