#include "qc/posterior_precision.h"

#include <cassert>

namespace brdf::qc {

PosteriorPrecision::PosteriorPrecision(const Eigen::MatrixXd& lambda, const Eigen::MatrixXd& a, const Eigen::MatrixXd& d_inv)
    : k_(a.cols()), n_(a.rows()) {
  assert(lambda.rows() == 3 * k_ && lambda.cols() == 3 * k_ && d_inv.rows() == n_ && d_inv.cols() == 3);
  if (n_ >= k_) {
    Eigen::MatrixXd p = lambda;
    for (int c = 0; c < 3; ++c) p.block(c * k_, c * k_, k_, k_) += a.transpose() * d_inv.col(c).asDiagonal() * a;
    direct_.emplace(p);
    return;
  }
  a_ = a;
  sqrt_d_inv_ = d_inv.cwiseSqrt();
  prior_cov_.resize(static_cast<std::size_t>(k_));
  for (Eigen::Index j = 0; j < k_; ++j) {
    Eigen::Matrix3d block;
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 3; ++d) block(c, d) = lambda(c * k_ + j, d * k_ + j);
    prior_cov_[static_cast<std::size_t>(j)] = block.inverse();
  }
  // B^T: channel c's block is A^T D_c^-1/2, at rows c K, columns c n.
  Eigen::MatrixXd bt = Eigen::MatrixXd::Zero(3 * k_, 3 * n_);
  for (int c = 0; c < 3; ++c) bt.block(c * k_, c * n_, k_, n_) = a.transpose() * sqrt_d_inv_.col(c).asDiagonal();
  lb_ = prior_solve(bt);
  Eigen::MatrixXd cm = times_b(lb_);
  cm.diagonal().array() += 1.0;
  c_.compute(cm);
}

Eigen::MatrixXd PosteriorPrecision::solve(const Eigen::MatrixXd& x) const {
  assert(x.rows() == 3 * k_);
  if (direct_) return direct_->solve(x);
  const Eigen::MatrixXd y = prior_solve(x);
  return y - lb_ * c_.solve(times_b(y));
}

Eigen::MatrixXd PosteriorPrecision::prior_solve(const Eigen::MatrixXd& x) const {
  Eigen::MatrixXd y(x.rows(), x.cols());
  for (Eigen::Index j = 0; j < k_; ++j) {
    const Eigen::Matrix3d& s = prior_cov_[static_cast<std::size_t>(j)];
    for (int c = 0; c < 3; ++c)
      y.row(c * k_ + j) = s(c, 0) * x.row(j) + s(c, 1) * x.row(k_ + j) + s(c, 2) * x.row(2 * k_ + j);
  }
  return y;
}

Eigen::MatrixXd PosteriorPrecision::times_b(const Eigen::MatrixXd& y) const {
  Eigen::MatrixXd out(3 * n_, y.cols());
  for (int c = 0; c < 3; ++c)
    out.middleRows(c * n_, n_).noalias() = sqrt_d_inv_.col(c).asDiagonal() * (a_ * y.middleRows(c * k_, k_));
  return out;
}

}  // namespace brdf::qc
