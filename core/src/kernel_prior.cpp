#include "brdf/kernel_prior.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace brdf {

KernelPosterior kernel_posterior(const Eigen::MatrixXd& a, const Eigen::Ref<const Eigen::MatrixXd>& u,
                                 const Eigen::VectorXd& y, const Eigen::VectorXd& w, double width, double eta,
                                 bool with_covariance) {
  if (!(width > 0 && eta > 0) || a.cols() != u.cols() || a.rows() != y.size() || (w.size() != 0 && w.size() != y.size()) ||
      u.rows() < 1)
    throw std::logic_error("kernel_posterior: inconsistent arguments");
  const Eigen::Index n = a.rows(), K = a.cols(), m = u.rows();
  const double s2 = width * width / static_cast<double>(m);
  Eigen::VectorXd noise = Eigen::VectorXd::Constant(n, eta / static_cast<double>(m));
  if (w.size() == n) noise.array() /= w.array();
  Eigen::MatrixXd mm = s2 * a * a.transpose();
  mm.diagonal() += noise;
  mm.diagonal().array() += 1e-12 * mm.diagonal().mean();  // keeps M definite for a vanishing eta
  const Eigen::LDLT<Eigen::MatrixXd> llt(mm);
  const Eigen::MatrixXd r = (-(a * u.transpose())).colwise() + y;  // n x m: r_j = y - A u_j
  const Eigen::MatrixXd mr = llt.solve(r);
  Eigen::VectorXd logw = -0.5 * r.cwiseProduct(mr).colwise().sum().transpose();
  logw.array() -= logw.maxCoeff();
  Eigen::VectorXd weight = logw.array().exp();
  weight /= weight.sum();
  const Eigen::VectorXd ubar = u.transpose() * weight;
  const Eigen::MatrixXd b = s2 * llt.solve(a).transpose();  // K x n: h^2/m A^T M^-1
  KernelPosterior out;
  out.mean = ubar + b * (r * weight);
  if (!out.mean.allFinite()) throw std::runtime_error("kernel_posterior: the posterior is not finite (M singular)");
  if (with_covariance) {
    const Eigen::MatrixXd ib = Eigen::MatrixXd::Identity(K, K) - b * a;
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(K, K);
    for (Eigen::Index j = 0; j < m; ++j)
      if (weight(j) > 1e-9) {
        const Eigen::VectorXd dj = u.row(j).transpose() - ubar;
        d.noalias() += weight(j) * dj * dj.transpose();
      }
    out.cov = s2 * ib + ib * d * ib.transpose();
  }
  return out;
}

}  // namespace brdf
