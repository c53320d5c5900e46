#include "brdf/outliers.h"

#include <algorithm>
#include <cmath>
#include <functional>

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

// More samples than components: C = A A^T / m + D through Woodbury's identity (Higham 2002, Sec. 13.1),
//   C^-1 = D^-1 - D^-1 A G^-1 A^T D^-1,   G = m I + A^T D^-1 A   (K x K),
// so alpha = C^-1 y and (C^-1)_ii cost O(n K^2), not O(n^3). Sample i's scale is the median |z| of the
// others without deleting i from their fits: with n > K samples one sample moves another's
// leave-one-out residual by about its leverage, K / n of it, and the exact deletion would cost O(n^2).
std::vector<double> robust_scores_many(const Eigen::MatrixXd& a, double m, const Eigen::MatrixXd& y, const Eigen::MatrixXd& s2,
                                       const std::vector<Eigen::Index>& keep) {
  const Eigen::Index n = static_cast<Eigen::Index>(keep.size());
  const Eigen::MatrixXd ak = a(keep, Eigen::all);
  std::vector<double> score(keep.size(), 0.0);
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXd d_inv(n), yc(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      d_inv(i) = 1.0 / s2(keep[i], c);
      yc(i) = y(keep[i], c);
    }
    const Eigen::MatrixXd dia = d_inv.asDiagonal() * ak;  // D^-1 A
    Eigen::MatrixXd g = ak.transpose() * dia;
    g.diagonal().array() += m;
    const Eigen::LLT<Eigen::MatrixXd> llt(g);
    const Eigen::VectorXd dy = d_inv.cwiseProduct(yc);
    const Eigen::VectorXd alpha = dy - dia * llt.solve(ak.transpose() * dy);
    const Eigen::MatrixXd gia = llt.solve(dia.transpose());  // G^-1 A^T D^-1, K x n
    const Eigen::VectorXd p_ii = d_inv - dia.cwiseProduct(gia.transpose()).rowwise().sum();
    std::vector<double> z(keep.size());
    for (Eigen::Index i = 0; i < n; ++i) z[static_cast<std::size_t>(i)] = std::abs(alpha(i)) / std::sqrt(p_ii(i));
    // The others' median: the sorted z without one copy of z_i.
    std::vector<double> sorted = z;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t mid = (sorted.size() - 1) / 2;
    for (std::size_t i = 0; i < z.size(); ++i) {
      const std::size_t at = static_cast<std::size_t>(std::lower_bound(sorted.begin(), sorted.end(), z[i]) - sorted.begin());
      const double others = at > mid ? sorted[mid] : sorted[mid + 1];
      score[i] = std::max(score[i], z[i] / std::max(1.0, 1.4826 * others));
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
  const Eigen::MatrixXd prior = n > K ? Eigen::MatrixXd() : Eigen::MatrixXd(a * a.transpose() / static_cast<double>(model.observations()));
  Eigen::MatrixXd s2 = Eigen::MatrixXd::Constant(n, 3, o.floor_sigma * o.floor_sigma);
  if (weights) s2 += weights->cwiseInverse();

  std::vector<Eigen::Index> keep(rows.size());
  for (Eigen::Index i = 0; i < n; ++i) keep[static_cast<std::size_t>(i)] = i;
  const int max_out = static_cast<int>((n - 1) / 4);
  // Up to K samples, the exact check on C (n x n), the worst sample left out per round; beyond, the
  // Woodbury form, and every sample above the threshold left out in one round (worst first, within
  // the limit): with one sample's influence on the others about K / n, one does not mask another.
  const bool many = n > K;
  for (;;) {
    const std::vector<double> sc = many ? robust_scores_many(a, static_cast<double>(model.observations()), y, s2, keep)
                                        : robust_scores(prior, y, s2, keep);
    for (std::size_t i = 0; i < keep.size(); ++i) out.scores[static_cast<std::size_t>(keep[i])] = sc[i];
    std::vector<std::size_t> above;
    for (std::size_t i = 0; i < sc.size(); ++i)
      if (sc[i] > o.threshold) above.push_back(i);
    const int room = max_out - static_cast<int>(out.rejected.size());
    if (above.empty() || room <= 0) break;
    std::stable_sort(above.begin(), above.end(), [&](std::size_t x, std::size_t y2) { return sc[x] > sc[y2]; });
    above.resize(many ? std::min<std::size_t>(above.size(), static_cast<std::size_t>(room)) : 1);
    for (const std::size_t w : above) out.rejected.push_back({static_cast<int>(keep[w]), sc[w]});
    std::sort(above.begin(), above.end(), std::greater<>());
    for (const std::size_t w : above) keep.erase(keep.begin() + static_cast<std::ptrdiff_t>(w));
  }
  return out;
}

}  // namespace brdf
