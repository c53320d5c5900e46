#include "brdf/pca.h"

#include <algorithm>
#include <cassert>
#include <cstring>

#include <Eigen/Eigenvalues>

namespace brdf {

Eigen::MatrixXd gram_matrix(const float* a, Eigen::Index p, Eigen::Index m) {
  // Each block is widened to double before its rank update: float products summed in double, so the
  // null component and the smallest real ones are not lost in float rounding of G.
  constexpr Eigen::Index kBlock = 2048;
  const Eigen::Index blocks = (p + kBlock - 1) / kBlock;
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(m, m);
#pragma omp parallel
  {
    Eigen::MatrixXd part(m, m);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> wide(kBlock, m);
#pragma omp for ordered schedule(static, 1)
    for (Eigen::Index b = 0; b < blocks; ++b) {
      const Eigen::Index r0 = b * kBlock, rows = std::min(kBlock, p - r0);
      wide.topRows(rows) = Eigen::Map<const RowMatrixXf>(a + r0 * m, rows, m).cast<double>();
      part.setZero();
      part.selfadjointView<Eigen::Lower>().rankUpdate(wide.topRows(rows).transpose());
#pragma omp ordered
      g.triangularView<Eigen::Lower>() += part;
    }
  }
  g.triangularView<Eigen::StrictlyUpper>() = g.transpose();
  return g;
}

PcaResult pca_in_place(LargeBuffer a, Eigen::Index p, Eigen::Index m, int max_components) {
  assert(m >= 2 && static_cast<std::size_t>(p * m) <= a.size());
  const Eigen::MatrixXd g = gram_matrix(a.data(), p, m);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(g);
  if (es.info() != Eigen::Success) throw std::runtime_error("eigen-decomposition of the Gram matrix failed");
  const Eigen::VectorXd lambda = es.eigenvalues().reverse();  // descending
  const double lmax = std::max(lambda(0), 0.0);
  Eigen::Index k = 0;
  while (k < m - 1 && lambda(k) > 1e-10 * lmax) ++k;
  if (max_components > 0) k = std::min<Eigen::Index>(k, max_components);

  PcaResult r;
  r.rows = p;
  r.sigma = lambda.head(k).cwiseSqrt();
  r.u = es.eigenvectors().rowwise().reverse().leftCols(k);
  for (Eigen::Index c = 0; c < k; ++c) {
    Eigen::Index at;
    r.u.col(c).cwiseAbs().maxCoeff(&at);
    if (r.u(at, c) < 0) r.u.col(c) *= -1.0;
  }
  // Q = A U, block by block, each block's result stored over rows already consumed (k < m).
  const Eigen::MatrixXf uf = r.u.cast<float>();
  constexpr Eigen::Index kBlock = 4096;
  RowMatrixXf tmp(kBlock, k);
  for (Eigen::Index r0 = 0; r0 < p; r0 += kBlock) {
    const Eigen::Index rows = std::min(kBlock, p - r0);
    const Eigen::Map<const RowMatrixXf> blk(a.data() + r0 * m, rows, m);
    tmp.topRows(rows).noalias() = blk * uf;
    std::memcpy(a.data() + r0 * k, tmp.data(), sizeof(float) * static_cast<std::size_t>(rows * k));
  }
  a.shrink(static_cast<std::size_t>(p * k));
  r.q_storage = std::move(a);
  return r;
}

PcaResult pca_scaled_components(const Eigen::Ref<const RowMatrixXf>& centered, int max_components) {
  const Eigen::Index p = centered.rows(), m = centered.cols();
  LargeBuffer a(static_cast<std::size_t>(p * m));
  Eigen::Map<RowMatrixXf>(a.data(), p, m) = centered;
  return pca_in_place(std::move(a), p, m, max_components);
}

}  // namespace brdf
