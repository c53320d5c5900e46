#include "brdf/kernel_prior.h"

#include <cmath>
#include <optional>
#include <vector>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace brdf {

namespace {

// M = h^2/m A A^T + diag(d) (n x n) as the posterior needs it: the quadratic forms r_j^T M^-1 r_j and
// B = h^2/m A^T M^-1. Up to as many samples as components through M's own factorisation; beyond, through
// the K x K one of Woodbury's identity (Higham 2002, "Accuracy and Stability of Numerical Algorithms",
// Sec. 13.1), so that the cost grows with n, not n^3:
//   M^-1 = D^-1 - D^-1 A G^-1 A^T D^-1,   G = m/h^2 I + A^T D^-1 A,
//   r^T M^-1 r = r^T D^-1 r - t^T G^-1 t  (t = A^T D^-1 r),   B = G^-1 A^T D^-1.
class SampleSystem {
 public:
  // d = noise + jitter (the jitter added last, as M's own factorisation always had it).
  SampleSystem(const Eigen::MatrixXd& a, const Eigen::MatrixXd& gram, const Eigen::VectorXd& noise, double jitter, double s2)
      : woodbury_(a.rows() > a.cols()), a_(&a) {
    if (woodbury_) {
      d_inv_ = (noise.array() + jitter).inverse().matrix();
      const Eigen::MatrixXd dia = d_inv_.asDiagonal() * a;  // D^-1 A
      Eigen::MatrixXd g = a.transpose() * dia;
      g.diagonal().array() += 1.0 / s2;
      g_.compute(g);
      b_ = g_.solve(dia.transpose());
    } else {
      Eigen::MatrixXd mm = gram;
      mm.diagonal() += noise;
      mm.diagonal().array() += jitter;
      m_.compute(mm);
      b_ = s2 * m_.solve(a).transpose();
    }
  }
  // r_j^T M^-1 r_j for every column r_j of r.
  Eigen::VectorXd quad(const Eigen::MatrixXd& r) const {
    if (!woodbury_) return r.cwiseProduct(m_.solve(r)).colwise().sum().transpose();
    const Eigen::MatrixXd dr = d_inv_.asDiagonal() * r;
    const Eigen::MatrixXd t = a_->transpose() * dr;
    return (r.cwiseProduct(dr).colwise().sum() - t.cwiseProduct(g_.solve(t)).colwise().sum()).transpose();
  }
  const Eigen::MatrixXd& b() const { return b_; }

 private:
  bool woodbury_;
  const Eigen::MatrixXd* a_;
  Eigen::VectorXd d_inv_;
  Eigen::LDLT<Eigen::MatrixXd> g_, m_;
  Eigen::MatrixXd b_;
};

// One channel: r = y - A U^T, the weights of the kernels and the posterior as in the header.
KernelPosterior channel_posterior(const Eigen::MatrixXd& a, const Eigen::Ref<const Eigen::MatrixXd>& u,
                                  const Eigen::MatrixXd& au, const Eigen::VectorXd& y, const SampleSystem& m_sys,
                                  double s2, bool with_covariance) {
  const Eigen::Index K = a.cols(), m = u.rows();
  const Eigen::MatrixXd r = (-au).colwise() + y;  // n x m: r_j = y - A u_j
  Eigen::VectorXd logw = -0.5 * m_sys.quad(r);
  logw.array() -= logw.maxCoeff();
  Eigen::VectorXd weight = logw.array().exp();
  weight /= weight.sum();
  const Eigen::VectorXd ubar = u.transpose() * weight;
  const Eigen::MatrixXd& b = m_sys.b();
  KernelPosterior out;
  out.mean = ubar + b * (r * weight);
  if (!out.mean.allFinite()) throw std::runtime_error("kernel_posterior: the posterior is not finite (M singular)");
  if (with_covariance) {
    const Eigen::MatrixXd ib = Eigen::MatrixXd::Identity(K, K) - b * a;
    // D = sum_j w_j (u_j - ubar)(u_j - ubar)^T over the centres that carry weight, as one product.
    std::vector<Eigen::Index> kept;
    for (Eigen::Index j = 0; j < m; ++j)
      if (weight(j) > 1e-9) kept.push_back(j);
    Eigen::MatrixXd spread(K, static_cast<Eigen::Index>(kept.size()));
    for (std::size_t i = 0; i < kept.size(); ++i)
      spread.col(static_cast<Eigen::Index>(i)) = std::sqrt(weight(kept[i])) * (u.row(kept[i]).transpose() - ubar);
    const Eigen::MatrixXd d = spread * spread.transpose();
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
  // M's diagonal: N = eta/m diag(1 / w), plus a 1e-12 relative jitter that keeps M definite for a
  // vanishing eta. The n x n gram is formed only when M is factorised itself.
  const Eigen::MatrixXd gram = n > a.cols() ? Eigen::MatrixXd() : Eigen::MatrixXd(s2 * a * a.transpose());
  auto system = [&](const Eigen::VectorXd& noise) {
    const double diag_mean = gram.size() ? (gram.diagonal() + noise).mean() : s2 * a.rowwise().squaredNorm().mean() + noise.mean();
    return SampleSystem(a, gram, noise, 1e-12 * diag_mean, s2);
  };
  const Eigen::VectorXd unweighted = Eigen::VectorXd::Constant(n, eta / static_cast<double>(m));
  std::vector<KernelPosterior> out;
  std::optional<SampleSystem> m_sys;
  // Without weights M, its factors and B are the same for every channel.
  for (Eigen::Index c = 0; c < y.cols(); ++c) {
    if (w.size() != 0 || c == 0) m_sys.emplace(system(w.size() != 0 ? Eigen::VectorXd(unweighted.array() / w.col(c).array()) : unweighted));
    out.push_back(channel_posterior(a, u, au, y.col(c), *m_sys, s2, with_covariance));
  }
  return out;
}

}  // namespace brdf
