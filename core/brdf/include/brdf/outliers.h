#pragma once
// Samples that disagree with the others beyond their uncertainty: a Gaussian leave-one-out predictive
// check under the model's own prior, per colour channel.
//
// Prior of a new material's mapped, mean-subtracted values y (eq. 1 minus mu) at the sample rows:
//   y ~ N(0, C),  C = A A^T / m + diag(s2),
// A the rows of Q at the samples (n x K, all components; training observation j is Q u_j with u_j a row
// of U, whose K columns are orthonormal over the m observations, so E[u u^T] = I / m), s2 a sample's
// mapped variance (1 / weight, the delta-method variance of its sigma, when given) plus a floor s0^2.
// Conditioning on the other samples gives sample i's leave-one-out residual and variance at once
// (Rasmussen and Williams 2006, "Gaussian Processes for Machine Learning", eq. 5.12):
//   r_i = (C^-1 y)_i / (C^-1)_ii,   var r_i = 1 / (C^-1)_ii,   z_i = r_i / sqrt(var r_i).
// A material unlike the training set inflates every z, so sample i's z is divided by the robust scale
// max(1, 1.4826 median |z_j|) of the others' z with i deleted from the set: an outlier enters every
// other sample's leave-one-out residual, and would otherwise hide behind the scale it inflates. A
// sample's score is its largest channel |z|; the worst sample above the threshold is left out and
// the check repeated on the rest, at most floor((n - 1) / 4) times, and
// never for fewer than 6 samples (too few to tell which one is wrong). The prior is the broad one of the
// whole training population, not the fit's: an optimal design leaves little redundancy between samples,
// and judging a sample by a fit that has already bent to it misses it, or accuses good ones.
#include <span>
#include <vector>

#include <Eigen/Core>

#include "brdf/model_file.h"
#include "brdf/model_lookup.h"

namespace brdf {

struct OutlierOptions {
  double threshold = 6.0;     // robust |z| above which a sample is left out
  double floor_sigma = 0.05;  // s0: mapped noise floor (about 5 % in f_r)
};

struct OutlierScore {
  int index = 0;       // sample index in the input
  double score = 0;    // its robust score when it was left out
};

struct OutlierCheck {
  std::vector<OutlierScore> rejected;  // in the order they were left out
  std::vector<double> scores;          // every sample's last score (left-out ones: at removal)
};

// y: n x 3 mapped, mean-subtracted targets; weights: optional n x 3 (inverse mapped variances).
OutlierCheck find_outliers(const Model& model, std::span<const RowBlend> rows, const Eigen::MatrixXd& y,
                           const Eigen::MatrixXd* weights, const OutlierOptions& o);

}  // namespace brdf
