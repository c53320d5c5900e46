#pragma once
// Principal components of a mean-subtracted observation matrix through its Gram matrix
// (Nielsen et al. 2015, eq. 5-6, computed the cheap way round):
//   A = (X - mu)^T  (p cells x m observations, float, row-major: a cell's observations are contiguous)
//   G = A^T A = U S^2 U^T   (m x m, accumulated in double)
//   Q = V S = A U           (p x k scaled components), V = A U S^-1 the principal components.
// After mean subtraction the rank is at most m - 1: the last component is always dropped, and so is
// any with S^2 <= 1e-10 * S_max^2 (duplicate observations), so no component has a zero singular value.
// Each component's sign is fixed (largest |u| entry positive). Deterministic for any thread count.
#include <Eigen/Core>

#include "brdf/large_buffer.h"

namespace brdf {

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct PcaResult {
  Eigen::VectorXd sigma;  // k singular values, descending
  Eigen::MatrixXd u;      // m x k left singular vectors (observation space)
  LargeBuffer q_storage;  // p x k row-major
  Eigen::Index rows = 0;

  Eigen::Map<const RowMatrixXf> q() const { return {q_storage.data(), rows, sigma.size()}; }
};

// Consumes `a` (p x m row-major, centred): Q is computed block by block into the same memory, so the
// whole PCA needs no second p x m array. max_components <= 0 keeps every non-null component.
PcaResult pca_in_place(LargeBuffer a, Eigen::Index p, Eigen::Index m, int max_components);

// The same on a copy (small problems, tests).
PcaResult pca_scaled_components(const Eigen::Ref<const RowMatrixXf>& centered, int max_components);

// A^T A of a p x m row-major float matrix, in double, summed over fixed blocks of rows in a fixed order.
Eigen::MatrixXd gram_matrix(const float* a, Eigen::Index p, Eigen::Index m);

}  // namespace brdf
