#pragma once
// QC figures of reconstructions (qc/figures.h), and how far they can be from the truth.
//
// Prediction: the design's directions are looked up in the model once (interpolated rows of Q, mean,
// reference, cosine weight: G, mu, rho_ref, cw), so the figures of coefficients c (k x 3) cost one
// product x = G_k c + mu and the inverse mapping of eq. 1 per direction.
//
// Uncertainty: the posterior of the model's coefficients u = (u_R, u_G, u_B) (all K components of
// each channel) given the samples, under a prior learnt from the model's own training materials
// (probabilistic PCA, Tipping and Bishop 1999, with the channels of a material kept together).
// Training observation 3t + c (material t, channel c) is x = mu + Q U_{3t+c}^T; per component j the
// three channels' coordinates of the training materials give a mean ubar_j and a 3 x 3 covariance
// S_j (regularised by 1 % of its mean variance, so that no colour change is impossible), the prior
// u_j ~ N(ubar_j, S_j). A sample i measures y_ic = A_i u_c + e_ic, A_i its (interpolated) row of Q,
// e_ic ~ N(0, s_ic^2 + s_r^2): s_ic the sample's mapped sigma (the delta method of reconstruction.h)
// and s_r the model's residual on materials outside its training set. Then (3K unknowns)
//   P = blockdiag_c(A^T D_c^-1 A) + Lambda,   u_post = P^-1 (A^T D_c^-1 y_c ; ... + Lambda ubar),
// Lambda the prior precision (S_j^-1 across the channels of component j), D_c = diag(s_ic^2 + s_r^2).
// P^-1 is applied as qc/posterior_precision.h says (Woodbury while n < K).
// The ensemble's members are draws from N(u_post, P^-1); their figures carry the uncertainty through
// the non-linear colour pipeline without linearising it. A member is u_post + P^-1 w with
//   w_c = A^T D_c^-1 (s_c o z_noise + s_r z_model) + (L_Lambda z_prior)_c,   Cov(w) = P,
// so that its three sources are drawn apart: z_noise from the scan's own stream (measurement noise is
// independent between two scans), z_model from the seed and the sample's index in the plan (what the
// model misses at a direction belongs to the material), z_prior from the seed (what no sample constrains).
// Two ensembles with the same seed and different noise streams pair member by member: in their
// difference, what is shared cancels and the two scans' noise adds; PosteriorOptions::difference_scale
// adds back the misfit of the difference itself (for a part whose shape differs from the reference's).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "brdf/model_file.h"
#include "brdf/reconstruction.h"
#include "qc/figures.h"

namespace brdf::qc {

class Predictor {
 public:
  // Throws InputError when a colour direction has no model cell near it.
  Predictor(const Model& model, const Design& design);

  const Model& model() const { return *model_; }
  const Design& design() const { return *design_; }
  // Figures of coefficients c (k x 3, k <= the model's components).
  Figures figures(const Eigen::MatrixXd& coef) const;
  // Figures of several coefficient sets in one product: coefs is k x 3n, set i in columns 3i..3i+2.
  std::vector<Figures> figures_each(const Eigen::MatrixXd& coefs) const;
  Figures figures(const Reconstruction& r) const { return figures(r.coefficients()); }
  // The prior (3K, index c K + j): mean and precision.
  const Eigen::VectorXd& prior_mean() const { return prior_mean_; }
  const Eigen::MatrixXd& prior_precision() const { return prior_precision_; }

 private:
  const Model* model_;
  const Design* design_;
  Eigen::MatrixXd g_;            // directions x K
  Eigen::ArrayXd mean_, ref_, cw_;
  std::vector<bool> valid_;      // a direction with no model cell near it is left out (figures.h)
  Eigen::VectorXd prior_mean_;
  Eigen::MatrixXd prior_precision_;
};

struct PosteriorOptions {
  double model_residual = 0.04;  // s_r, mapped units (docs/qc.md)
  int members = 100;
  std::uint64_t seed = 1;
  std::uint64_t noise_stream = 0;  // the scan's own measurement-noise draws: different for two scans compared
  // False for values known without noise (a reference material's own values at a part's directions):
  // the samples' sigmas still weight the fit as the part's do, but no noise is drawn, so the members'
  // covariance is P^-1 (P - A^T D^-1 S D^-1 A) P^-1 (S the samples' mapped variances): that of the same
  // estimator given noiseless values.
  bool draw_noise = true;
  // lambda >= 0 (qc/difference_scale.h): this scan's own model and prior draws, added to those it shares
  // with an ensemble of the same seed, z = z_shared + lambda z_own (z_own from this scan's stream).
  // 0 for the reference and for a part of its shape, whose difference from it then has no misfit of its
  // own; a part whose shape differs has one of lambda times a training material's.
  double difference_scale = 0;
};

struct Ensemble {
  Figures estimate;                // the reconstruction's own figures
  std::vector<Figures> members;    // draws from the posterior
};

// The ensemble of a reconstruction r (from reconstruct()) with the model p was built on.
Ensemble ensemble(const Predictor& p, const Reconstruction& r, const PosteriorOptions& o);

// An exact ensemble (a reference known without error): every member is the estimate.
Ensemble exact_ensemble(const Figures& f, std::size_t members);

}  // namespace brdf::qc
