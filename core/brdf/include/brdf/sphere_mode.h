#pragma once
// Image-based acquisition (Nielsen et al. 2015, Sec. 9): one image of a sphere at a fixed angle theta_d
// between light and camera measures every (theta_h, phi_d) cell of that theta_d slice. Choosing n images
// is choosing n of the 90 theta_d slices.
//
// With all rows of the chosen slices, A^T A = sum_j G_j (the slices' Gram matrices, K x K), so both
// objectives and the reconstruction only need G_j and, per material, b_j = A_j^T (x_j - mu_j):
//   condition: kappa of sum_j G_j (all K components: a slice has thousands of rows);
//   replay:    E m p = ||S_k (R - P_k)||_F^2 + sum_{i>=k} sigma_i^2,  R = (G_kk + eta I)^-1 G_k:
//   ridge:     c = (G_kk + eta I)^-1 sum_j b_j[:k].
#include <vector>

#include "brdf/evaluation.h"
#include "brdf/model_file.h"
#include "brdf/reconstruction.h"

namespace brdf {

struct SliceGrams {
  std::vector<Eigen::MatrixXd> gram;  // 90 slices, K x K each
  std::vector<int> rows_per_slice;
};

SliceGrams slice_grams(const Model& model);

enum class SliceObjective { condition_number, replay };

double slice_objective(const Model& model, const SliceGrams& g, const std::vector<int>& slices, SliceObjective obj,
                       const RidgeSettings& s);

struct SliceSet {
  std::vector<int> slices;  // theta_d bins
  double objective = 0;
};

// Greedy addition of the best slice, then exchange of each chosen slice for any other until no exchange
// improves. Deterministic. Throws InputError for n outside [1, 90].
SliceSet optimize_slices(const Model& model, const SliceGrams& g, int n, SliceObjective obj, const RidgeSettings& s);

// The ridge settings in sphere mode: all components, eta = 40, for both pipelines. (Choosing eta by the
// replay error, as point mode does, picks eta ~ 0.01 here: with thousands of samples per image and every
// component, the training observations need no regularisation, but new materials do. Measured on the
// paper's 10 with Table 2: eta = 1 gives 0.328, eta = 40 gives 0.259 at n = 1. docs/accuracy.md.)
RidgeSettings choose_slice_settings(const Model& model, Pipeline p);

// Per material and slice: b_j = A_j^T (x_j - mu_j), K x 3.
std::vector<Eigen::MatrixXd> slice_projections(const Model& model, const TestMaterial& t);

// Coefficients (k x 3) of the reconstruction from whole slices.
Eigen::MatrixXd slice_coefficients(const Model& model, const SliceGrams& g, const std::vector<Eigen::MatrixXd>& b,
                                   const std::vector<int>& slices, const RidgeSettings& s);

// Mapped RMSE per channel of the reconstruction from whole slices.
Eigen::Vector3d evaluate_slices(const Model& model, const SliceGrams& g, const std::vector<Eigen::MatrixXd>& b,
                                const TestMaterial& t, const std::vector<int>& slices, const RidgeSettings& s);

}  // namespace brdf
