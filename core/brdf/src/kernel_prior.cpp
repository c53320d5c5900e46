#include "brdf/kernel_prior.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace brdf {

namespace {

// One channel: M's factorisation, r = y - A U^T and B = h^2/m A^T M^-1 as in the header.
KernelPosterior channel_posterior(const Eigen::MatrixXd& a, const Eigen::Ref<const Eigen::MatrixXd>& u,
                                  const Eigen::MatrixXd& au, const Eigen::VectorXd& y,
                                  const Eigen::LDLT<Eigen::MatrixXd>& ldlt, const Eigen::MatrixXd& b, double s2,
                                  bool with_covariance) {
  const Eigen::Index K = a.cols(), m = u.rows();
  const Eigen::MatrixXd r = (-au).colwise() + y;  // n x m: r_j = y - A u_j
  const Eigen::MatrixXd mr = ldlt.solve(r);
  Eigen::VectorXd logw = -0.5 * r.cwiseProduct(mr).colwise().sum().transpose();
  logw.array() -= logw.maxCoeff();
  Eigen::VectorXd weight = logw.array().exp();
  weight /= weight.sum();
  const Eigen::VectorXd ubar = u.transpose() * weight;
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

}  // namespace

std::vector<KernelPosterior> kernel_posterior(const Eigen::MatrixXd& a, const Eigen::Ref<const Eigen::MatrixXd>& u,
                                              const Eigen::MatrixXd& y, const Eigen::MatrixXd& w, double width,
                                              double eta, bool with_covariance) {
  if (!(width > 0 && eta > 0) || a.cols() != u.cols() || a.rows() != y.rows() ||
      (w.size() != 0 && (w.rows() != y.rows() || w.cols() != y.cols())) || u.rows() < 1)
    throw std::logic_error("kernel_posterior: inconsistent arguments");
  const Eigen::Index n = a.rows(), m = u.rows();
  const double s2 = width * width / static_cast<double>(m);
  const Eigen::MatrixXd au = a * u.transpose();  // n x m, the same for every channel
  const Eigen::MatrixXd gram = s2 * a * a.transpose();
  // M = h^2/m A A^T + eta/m diag(1 / w), plus a 1e-12 relative jitter that keeps it definite for a
  // vanishing eta; without weights M, its factors and B are the same for every channel.
  auto factor = [&](const Eigen::VectorXd& noise) {
    Eigen::MatrixXd mm = gram;
    mm.diagonal() += noise;
    mm.diagonal().array() += 1e-12 * mm.diagonal().mean();
    return Eigen::LDLT<Eigen::MatrixXd>(mm);
  };
  const Eigen::VectorXd unweighted = Eigen::VectorXd::Constant(n, eta / static_cast<double>(m));
  std::vector<KernelPosterior> out;
  Eigen::LDLT<Eigen::MatrixXd> ldlt;
  Eigen::MatrixXd b;
  for (Eigen::Index c = 0; c < y.cols(); ++c) {
    if (w.size() != 0 || c == 0) {
      ldlt = factor(w.size() != 0 ? Eigen::VectorXd(unweighted.array() / w.col(c).array()) : unweighted);
      b = s2 * ldlt.solve(a).transpose();  // K x n: h^2/m A^T M^-1
    }
    out.push_back(channel_posterior(a, u, au, y.col(c), ldlt, b, s2, with_covariance));
  }
  return out;
}

}  // namespace brdf
