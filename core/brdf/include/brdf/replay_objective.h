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
#include <span>

#include "brdf/model_file.h"
#include "brdf/reconstruction.h"

namespace brdf {

// Mean squared mapped error (per cell, per observation) of reconstructing the training observations
// from their values at `rows` (model rows) with settings s.
double replay_objective(const Model& model, std::span<const std::int32_t> rows, const RidgeSettings& s);

}  // namespace brdf
