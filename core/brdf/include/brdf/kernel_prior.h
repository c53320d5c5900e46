#pragma once
// Reconstruction under a kernel-density prior over the model's training materials: the posterior
// mean of the coefficients c (x = mu + Q c) given a few mapped samples y = A c + e.
//
// Eq. 12 is the posterior mean under one Gaussian prior c ~ N(0, I / m) (the training observations'
// coordinates U(j, :) have that covariance) and noise e ~ N(0, eta / m): a material is assumed to lie
// anywhere in the ellipsoid of the training set. The kernel prior keeps the training set's shape:
//   p(c) = 1/m sum_j N(c; u_j, h^2 I / m),        u_j = U(j, :)^T, h the kernel width,
// a Gaussian mixture whose posterior is again one (Bishop 2006, Sec. 2.3.3 per component):
//   M = h^2/m A A^T + N,   N = eta/m diag(1 / w)   (w the sample weights, mean 1; 1 without),
//   r_j = y - A u_j,       weight_j ∝ exp(-r_j^T M^-1 r_j / 2),
//   mean = sum_j weight_j (u_j + h^2/m A^T M^-1 r_j) = ubar + B rbar,   B = h^2/m A^T M^-1,
//   cov  = h^2/m (I - B A) + (I - B A) D (I - B A)^T,   D = sum_j weight_j (u_j - ubar)(u_j - ubar)^T.
// Near a training material the samples pick out its neighbours and the highlight shape they share,
// which one Gaussian over all materials averages away. With h = 1 each kernel has the training set's
// own covariance; far from every training material the weights spread and the estimate tends to eq. 12.
#include <vector>

#include <Eigen/Core>

namespace brdf {

struct KernelPosterior {
  Eigen::VectorXd mean;  // K
  Eigen::MatrixXd cov;   // K x K; empty unless asked for
};

// a: n x K rows of Q at the samples (all K components); u: m x K training coordinates; y: n x C mapped,
// mean-subtracted values, one column per channel; w: n x C sample weights (empty for none); width h > 0,
// eta > 0. One posterior per column: the centres at the samples, A u_j, are computed once for all.
std::vector<KernelPosterior> kernel_posterior(const Eigen::MatrixXd& a, const Eigen::Ref<const Eigen::MatrixXd>& u,
                                              const Eigen::MatrixXd& y, const Eigen::MatrixXd& w, double width,
                                              double eta, bool with_covariance);

}  // namespace brdf
