#pragma once
// Cross-validation of the reconstruction settings (k, eta) over the model's own training materials,
// computed exactly in the model's coefficient space (no cell volume is touched).
//
// Training observation j is x_j - mu = V z_j with V = Q S^-1 (orthonormal columns, Q^T Q = S^2) and
// z_j = S U(j, :)^T. Fold f holds out the materials t with t mod F = f (all three channels of a
// material together). The fold's own PCA is that of the other observations about their mean zbar:
//   Z_T - zbar 1^T = W L R^T,   V_f = V W,   Q_f = V W L' (L' = L sqrt(m / m_T), so eta keeps the
//   scale it has on the full model).
// A held-out observation h has d_h = z_h - zbar; measured at rows with V-rows A_V (n x K) it gives
// y = A_V d_h, reconstructed with eq. 12 on the first k columns of A_f = A_V W L':
//   c = A_k^T (A_k A_k^T + eta I)^-1 y        (the dual form; A_k A_k^T = E diag(lambda) E^T once per k)
// and its full-volume squared error is exactly ||W_k L'_k c - d_h||^2 (V orthonormal). The criterion is
// the mean over held-out observations of the RMSE sqrt(||.||^2 / p), the figure accuracy reports use.
// A material outside the training population also differs from every fold's span at the samples; that
// part is modelled as independent noise of sigma tau on each sample's mapped value, which adds its
// expected error tau^2 tr(G^-1 A_k L'_k^2 A_k^T G^-1) = tau^2 sum_i h_i / (lambda_i + eta)^2
// (h_i = ||(E^T A_k L'_k)_i||^2) to every held-out squared error: settings that amplify what the
// model cannot explain are penalised.
// rho_ref and cw stay the full model's: the held-out materials' share of the per-cell median is not
// removed, a small optimism.
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "brdf/model_file.h"
#include "brdf/model_lookup.h"

namespace brdf {

struct CvFold {
  Eigen::MatrixXd basis;  // K x K_f: W L'
  Eigen::MatrixXd held;   // K x h: d_h of the held-out observations
};

struct CvFolds {
  std::vector<CvFold> folds;
  std::size_t cells = 0;  // p
};

// The folds of a model (at most `folds`, fewer if it has fewer materials; none for fewer than 4).
// Cached per model checksum: the decompositions are computed once per process.
std::shared_ptr<const CvFolds> cv_folds(const Model& model, int folds = 10);

// Mean cross-validated mapped RMSE of every (k, eta) pair for samples at `rows`: result[a][b] for
// ks[a], etas[b]. ks beyond a fold's rank are clamped to it.
std::vector<std::vector<double>> cv_errors(const Model& model, const CvFolds& folds, std::span<const RowBlend> rows,
                                           std::span<const int> ks, std::span<const double> etas, double noise_sigma);

}  // namespace brdf
