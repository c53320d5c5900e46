#include "brdf/settings_cv.h"

#include <cmath>
#include <map>
#include <mutex>

#include <Eigen/Eigenvalues>

namespace brdf {
namespace {

CvFold make_fold(const Eigen::MatrixXd& z, const std::vector<Eigen::Index>& train,
                 const std::vector<Eigen::Index>& held, Eigen::Index m) {
  const Eigen::Index K = z.rows();
  Eigen::MatrixXd zt(K, static_cast<Eigen::Index>(train.size()));
  for (std::size_t i = 0; i < train.size(); ++i) zt.col(static_cast<Eigen::Index>(i)) = z.col(train[i]);
  const Eigen::VectorXd zbar = zt.rowwise().mean();
  zt.colwise() -= zbar;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(zt * zt.transpose());  // W L^2 W^T, ascending
  const Eigen::VectorXd l2 = es.eigenvalues().reverse();
  const double floor = 1e-10 * std::max(l2(0), 0.0);
  Eigen::Index kf = 0;
  while (kf < l2.size() && l2(kf) > floor) ++kf;
  const double rescale = std::sqrt(static_cast<double>(m) / static_cast<double>(train.size()));
  CvFold f;
  f.basis = es.eigenvectors().rowwise().reverse().leftCols(kf);  // W
  for (Eigen::Index i = 0; i < kf; ++i) f.basis.col(i) *= std::sqrt(l2(i)) * rescale;
  f.held.resize(K, static_cast<Eigen::Index>(held.size()));
  for (std::size_t i = 0; i < held.size(); ++i) f.held.col(static_cast<Eigen::Index>(i)) = z.col(held[i]) - zbar;
  return f;
}

}  // namespace

std::shared_ptr<const CvFolds> cv_folds(const Model& model, int folds) {
  static std::mutex mutex;
  static std::map<std::pair<std::uint64_t, int>, std::shared_ptr<const CvFolds>> cache;
  const std::lock_guard lock(mutex);
  auto& slot = cache[{model.checksum(), folds}];
  if (slot) return slot;

  auto out = std::make_shared<CvFolds>();
  out->cells = model.cell_count();
  const auto u = model.u();
  const Eigen::Index m = u.rows(), K = u.cols();
  const Eigen::Map<const Eigen::VectorXd> sigma(model.sigma().data(), K);
  const Eigen::MatrixXd z = sigma.asDiagonal() * u.transpose();  // K x m
  const Eigen::Index materials = m / 3;
  const int f_count = static_cast<int>(std::min<Eigen::Index>(folds, materials));
  if (materials >= 4 && f_count >= 2)
    for (int f = 0; f < f_count; ++f) {
      std::vector<Eigen::Index> train, held;
      for (Eigen::Index t = 0; t < materials; ++t)
        for (Eigen::Index c = 0; c < 3; ++c) (t % f_count == f ? held : train).push_back(3 * t + c);
      out->folds.push_back(make_fold(z, train, held, m));
    }
  slot = out;
  return slot;
}

std::vector<std::vector<double>> cv_errors(const Model& model, const CvFolds& folds, std::span<const RowBlend> rows,
                                           std::span<const int> ks, std::span<const double> etas, double noise_sigma) {
  const int K = model.components();
  const Eigen::Index n = static_cast<Eigen::Index>(rows.size());
  Eigen::MatrixXd v_rows(n, K);  // rows of V = Q S^-1
  for (Eigen::Index i = 0; i < n; ++i) {
    const ModelPoint p = model_point(model, rows[static_cast<std::size_t>(i)], K);
    for (int j = 0; j < K; ++j) v_rows(i, j) = p.q(j) / model.sigma()[static_cast<std::size_t>(j)];
  }
  std::vector<std::vector<double>> sum(ks.size(), std::vector<double>(etas.size(), 0.0));
  double count = 0;
  const double p = static_cast<double>(folds.cells);
  for (const CvFold& f : folds.folds) {
    const Eigen::Index kf = f.basis.cols();
    const Eigen::MatrixXd a_f = v_rows * f.basis;  // n x K_f
    const Eigen::MatrixXd y = v_rows * f.held;     // n x h
    const Eigen::VectorXd l = f.basis.colwise().norm().transpose();
    const Eigen::MatrixXd w = f.basis * l.cwiseInverse().asDiagonal();
    const Eigen::MatrixXd wd = w.transpose() * f.held;  // K_f x h
    const Eigen::RowVectorXd d2 = f.held.colwise().squaredNorm();
    count += static_cast<double>(f.held.cols());
    for (std::size_t a = 0; a < ks.size(); ++a) {
      const Eigen::Index k = std::clamp<Eigen::Index>(ks[a], 1, kf);
      const Eigen::MatrixXd ak = a_f.leftCols(k);
      // The ridge solve (A_k^T A_k + eta I)^-1 A_k^T y = F diag(1 / (lambda + eta)) B for every eta from
      // one eigendecomposition: of A_k A_k^T (n x n; F = A_k^T E, B = E^T y) up to k samples, of A_k^T A_k
      // (k x k; F = V, B = V^T A_k^T y, the push-through identity) beyond, so the cost grows with n.
      // h_i = |L_k F_i|^2 (lambda_i with F = V) gives the noise term sum_i h_i / (lambda_i + eta)^2.
      const bool by_components = n > k;
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(by_components ? Eigen::MatrixXd(ak.transpose() * ak)
                                                                      : Eigen::MatrixXd(ak * ak.transpose()));
      const Eigen::VectorXd lambda = es.eigenvalues().array().max(0.0);
      const Eigen::MatrixXd b = by_components ? Eigen::MatrixXd(es.eigenvectors().transpose() * (ak.transpose() * y))
                                              : Eigen::MatrixXd(es.eigenvectors().transpose() * y);  // r x h
      const Eigen::MatrixXd fk = by_components ? es.eigenvectors() : Eigen::MatrixXd(ak.transpose() * es.eigenvectors());  // k x r
      Eigen::VectorXd h = (l.head(k).asDiagonal() * fk).colwise().squaredNorm().transpose();  // r
      if (by_components) h.array() *= lambda.array();
      for (std::size_t e = 0; e < etas.size(); ++e) {
        const Eigen::VectorXd inv = (lambda.array() + etas[e]).inverse();
        const Eigen::MatrixXd lc = l.head(k).asDiagonal() * (fk * (inv.asDiagonal() * b));  // k x h: L'_k c
        const double noise = noise_sigma * noise_sigma * (h.array() * inv.array().square()).sum();
        const Eigen::RowVectorXd err =
            (lc.colwise().squaredNorm() - 2.0 * (lc.cwiseProduct(wd.topRows(k))).colwise().sum() + d2).array() + noise;
        sum[a][e] += (err.array().max(0.0) / p).sqrt().sum();
      }
    }
  }
  for (auto& r : sum)
    for (double& v : r) v = count > 0 ? v / count : std::numeric_limits<double>::infinity();
  return sum;
}

}  // namespace brdf
