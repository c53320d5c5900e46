#include "brdf/replay_objective.h"

#include <Eigen/Cholesky>

namespace brdf {

double replay_objective(const Model& model, std::span<const std::int32_t> rows, const RidgeSettings& s) {
  const Eigen::Index n = static_cast<Eigen::Index>(rows.size()), K = model.components();
  const Eigen::Index k = std::min<Eigen::Index>(s.components, K);
  const Eigen::Map<const Eigen::VectorXd> sigma(model.sigma().data(), K);
  Eigen::MatrixXd a(n, K);
  for (Eigen::Index i = 0; i < n; ++i)
    a.row(i) = Eigen::Map<const Eigen::RowVectorXf>(model.q_row(static_cast<std::size_t>(rows[i])), K).cast<double>();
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
  return std::max(e, 0.0) / (static_cast<double>(model.observations()) * static_cast<double>(model.cell_count()));
}

}  // namespace brdf
