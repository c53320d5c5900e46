#include "brdf/outliers.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

namespace brdf {
namespace {

double median_of(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Robust |z| per sample in `keep` (largest over channels).
std::vector<double> robust_scores(const Eigen::MatrixXd& prior, const Eigen::MatrixXd& y, const Eigen::MatrixXd& s2,
                                  const std::vector<Eigen::Index>& keep) {
  const Eigen::Index n = static_cast<Eigen::Index>(keep.size());
  std::vector<double> score(keep.size(), 0.0);
  for (int c = 0; c < 3; ++c) {
    Eigen::MatrixXd cov(n, n);
    Eigen::VectorXd yc(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      yc(i) = y(keep[i], c);
      for (Eigen::Index j = 0; j < n; ++j) cov(i, j) = prior(keep[i], keep[j]);
      cov(i, i) += s2(keep[i], c);
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(cov);  // positive definite: s2 > 0
    const Eigen::MatrixXd inv = llt.solve(Eigen::MatrixXd::Identity(n, n));
    const Eigen::VectorXd alpha = inv * yc;
    std::vector<double> others(keep.size() - 1);
    for (Eigen::Index i = 0; i < n; ++i) {
      // Sample i's scale from the others' z with i deleted, P = C^-1 (block inverse of C without i):
      //   alpha'_j = alpha_j - P_ji alpha_i / P_ii,   P'_jj = P_jj - P_ji^2 / P_ii.
      std::size_t o = 0;
      for (Eigen::Index j = 0; j < n; ++j) {
        if (j == i) continue;
        const double a_j = alpha(j) - inv(j, i) * alpha(i) / inv(i, i);
        const double p_jj = inv(j, j) - inv(j, i) * inv(j, i) / inv(i, i);
        others[o++] = std::abs(a_j) / std::sqrt(p_jj);
      }
      const double scale = std::max(1.0, 1.4826 * median_of(others));
      const double z = std::abs(alpha(i)) / std::sqrt(inv(i, i));
      score[static_cast<std::size_t>(i)] = std::max(score[static_cast<std::size_t>(i)], z / scale);
    }
  }
  return score;
}

}  // namespace

OutlierCheck find_outliers(const Model& model, std::span<const RowBlend> rows, const Eigen::MatrixXd& y,
                           const Eigen::MatrixXd* weights, const OutlierOptions& o) {
  const Eigen::Index n = static_cast<Eigen::Index>(rows.size());
  OutlierCheck out;
  out.scores.assign(rows.size(), 0.0);
  if (n < 6) return out;
  const int K = model.components();
  Eigen::MatrixXd a(n, K);
  for (Eigen::Index i = 0; i < n; ++i) a.row(i) = model_point(model, rows[static_cast<std::size_t>(i)], K).q;
  const Eigen::MatrixXd prior = a * a.transpose() / static_cast<double>(model.observations());
  Eigen::MatrixXd s2 = Eigen::MatrixXd::Constant(n, 3, o.floor_sigma * o.floor_sigma);
  if (weights) s2 += weights->cwiseInverse();

  std::vector<Eigen::Index> keep(rows.size());
  for (Eigen::Index i = 0; i < n; ++i) keep[static_cast<std::size_t>(i)] = i;
  const int max_out = static_cast<int>((n - 1) / 4);
  for (;;) {
    const std::vector<double> sc = robust_scores(prior, y, s2, keep);
    for (std::size_t i = 0; i < keep.size(); ++i) out.scores[static_cast<std::size_t>(keep[i])] = sc[i];
    const auto worst = std::max_element(sc.begin(), sc.end());
    if (*worst <= o.threshold || static_cast<int>(out.rejected.size()) >= max_out) break;
    const std::size_t w = static_cast<std::size_t>(worst - sc.begin());
    out.rejected.push_back({static_cast<int>(keep[w]), *worst});
    keep.erase(keep.begin() + static_cast<std::ptrdiff_t>(w));
  }
  return out;
}

}  // namespace brdf
