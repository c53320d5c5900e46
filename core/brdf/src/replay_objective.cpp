#include "brdf/replay_objective.h"

#include <Eigen/Cholesky>

namespace brdf {
namespace {

Eigen::MatrixXd q_rows(const Model& model, std::span<const std::int32_t> rows) {
  const Eigen::Index n = static_cast<Eigen::Index>(rows.size()), K = model.components();
  Eigen::MatrixXd a(n, K);
  for (Eigen::Index i = 0; i < n; ++i)
    a.row(i) = Eigen::Map<const Eigen::RowVectorXf>(model.q_row(static_cast<std::size_t>(rows[i])), K).cast<double>();
  return a;
}

double per_cell_and_observation(const Model& model, double e) {
  return std::max(e, 0.0) / (static_cast<double>(model.observations()) * static_cast<double>(model.cell_count()));
}

}  // namespace

double replay_objective(const Model& model, std::span<const std::int32_t> rows, const RidgeSettings& s) {
  const Eigen::Index K = model.components();
  const Eigen::Index k = std::min<Eigen::Index>(s.components, K);
  const Eigen::Map<const Eigen::VectorXd> sigma(model.sigma().data(), K);
  const Eigen::MatrixXd a = q_rows(model, rows);
  const Eigen::MatrixXd ak = a.leftCols(k);
  Eigen::MatrixXd g = ak * ak.transpose();
  g.diagonal().array() += s.eta;
  const Eigen::MatrixXd b1 = ak * sigma.head(k).array().square().matrix().asDiagonal() * ak.transpose();
  const Eigen::MatrixXd b2 = a * a.transpose();
  const Eigen::LLT<Eigen::MatrixXd> llt(g);
  const Eigen::MatrixXd gb1 = llt.solve(b1);  // G^-1 B1
  const Eigen::MatrixXd gb2 = llt.solve(b2);  // G^-1 B2
  const double e = (gb1.array() * gb2.transpose().array()).sum()  // tr(G^-1 B1 G^-1 B2)
                   - 2.0 * gb1.trace() + sigma.squaredNorm();
  return per_cell_and_observation(model, e);
}

ReplayBorder::ReplayBorder(const Model& model, std::span<const std::int32_t> base, const RidgeSettings& s)
    : model_(model), k_(std::min<Eigen::Index>(s.components, model.components())), eta_(s.eta) {
  const Eigen::Map<const Eigen::VectorXd> sigma(model.sigma().data(), model.components());
  sigma2_sum_ = sigma.squaredNorm();
  sigma2_ = sigma.head(k_).array().square();
  a_ = q_rows(model, base);
  a_s2_ = a_.leftCols(k_) * sigma2_.asDiagonal();
  const Eigen::Index m = a_.rows();
  if (m == 0) return;
  Eigen::MatrixXd g = a_.leftCols(k_) * a_.leftCols(k_).transpose();
  g.diagonal().array() += eta_;
  h0_ = Eigen::LLT<Eigen::MatrixXd>(g).solve(Eigen::MatrixXd::Identity(m, m));
  b1_ = a_s2_ * a_.leftCols(k_).transpose();
  b2_ = a_ * a_.transpose();
  const Eigen::MatrixXd hb1 = h0_ * b1_, hb2 = h0_ * b2_;
  t1_ = hb1.trace();
  t2_ = (hb1.array() * hb2.transpose().array()).sum();
}

double ReplayBorder::with(std::int32_t row) const {
  const Eigen::VectorXd q =
      Eigen::Map<const Eigen::VectorXf>(model_.q_row(static_cast<std::size_t>(row)), model_.components()).cast<double>();
  const auto qk = q.head(k_);
  const double gamma = qk.squaredNorm() + eta_;
  const double beta1 = (qk.array().square() * sigma2_.array()).sum();
  const double beta2 = q.squaredNorm();
  if (a_.rows() == 0)  // G = gamma: tr(G^-1 B1 G^-1 B2) = beta1 beta2 / gamma^2
    return per_cell_and_observation(model_, beta1 * beta2 / (gamma * gamma) - 2.0 * beta1 / gamma + sigma2_sum_);
  const Eigen::VectorXd g = a_.leftCols(k_) * qk, b1 = a_s2_ * qk, b2 = a_ * q;
  const Eigen::VectorXd h = h0_ * g;
  const double s = gamma - g.dot(h);
  const Eigen::VectorXd r1 = b1_ * h - b1, r2 = b2_ * h - b2;  // B w = [r; b^T h - beta]
  const double w_b1_w = h.dot(r1) - (b1.dot(h) - beta1), w_b2_w = h.dot(r2) - (b2.dot(h) - beta2);
  const double cross = r1.dot(h0_ * r2);                         // (B1 w)^T [[H0,0],[0,0]] (B2 w)
  const double tr_hb1hb2 = t2_ + 2.0 * cross / s + w_b1_w * w_b2_w / (s * s);
  const double tr_hb1 = t1_ + w_b1_w / s;
  return per_cell_and_observation(model_, tr_hb1hb2 - 2.0 * tr_hb1 + sigma2_sum_);
}

}  // namespace brdf
