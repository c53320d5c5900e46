#include "brdf/sphere_mode.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "base/error.h"

namespace brdf {
namespace {

Eigen::MatrixXd summed(const SliceGrams& g, const std::vector<int>& slices) {
  Eigen::MatrixXd s = g.gram[static_cast<std::size_t>(slices[0])];
  for (std::size_t i = 1; i < slices.size(); ++i) s += g.gram[static_cast<std::size_t>(slices[i])];
  return s;
}

}  // namespace

SliceGrams slice_grams(const Model& model) {
  const Eigen::Index K = model.components();
  std::vector<std::vector<std::int32_t>> members(merl::kThetaDBins);
  for (std::size_t r = 0; r < model.cell_count(); ++r)
    members[static_cast<std::size_t>(merl::cell_of(model.cells()[r]).theta_d)].push_back(static_cast<std::int32_t>(r));
  SliceGrams g;
  g.gram.assign(merl::kThetaDBins, Eigen::MatrixXd::Zero(K, K));
  g.rows_per_slice.resize(merl::kThetaDBins);
#pragma omp parallel for schedule(dynamic, 1)
  for (int j = 0; j < merl::kThetaDBins; ++j) {
    const auto& rows = members[static_cast<std::size_t>(j)];
    g.rows_per_slice[static_cast<std::size_t>(j)] = static_cast<int>(rows.size());
    constexpr std::size_t kBlock = 1024;
    Eigen::MatrixXd a(static_cast<Eigen::Index>(kBlock), K);
    Eigen::MatrixXd& out = g.gram[static_cast<std::size_t>(j)];
    for (std::size_t s = 0; s < rows.size(); s += kBlock) {
      const std::size_t n = std::min(kBlock, rows.size() - s);
      for (std::size_t i = 0; i < n; ++i)
        a.row(static_cast<Eigen::Index>(i)) =
            Eigen::Map<const Eigen::RowVectorXf>(model.q_row(static_cast<std::size_t>(rows[s + i])), K).cast<double>();
      out.selfadjointView<Eigen::Lower>().rankUpdate(a.topRows(static_cast<Eigen::Index>(n)).transpose());
    }
    out.triangularView<Eigen::StrictlyUpper>() = out.transpose();
  }
  return g;
}

double slice_objective(const Model& model, const SliceGrams& g, const std::vector<int>& slices, SliceObjective obj,
                       const RidgeSettings& s) {
  const Eigen::MatrixXd sum = summed(g, slices);
  const Eigen::Index K = sum.rows();
  if (obj == SliceObjective::condition_number) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(sum, Eigen::EigenvaluesOnly);
    const double lmin = es.eigenvalues()(0), lmax = es.eigenvalues()(K - 1);
    return lmin > lmax * 1e-15 ? std::sqrt(lmax / lmin) : std::numeric_limits<double>::infinity();
  }
  const Eigen::Index k = std::min<Eigen::Index>(s.components, K);
  const Eigen::Map<const Eigen::VectorXd> sigma(model.sigma().data(), K);
  Eigen::MatrixXd m = sum.topLeftCorner(k, k);
  m.diagonal().array() += s.eta;
  Eigen::MatrixXd r = m.llt().solve(sum.topRows(k));  // k x K
  r.leftCols(k) -= Eigen::MatrixXd::Identity(k, k);
  const double e = (sigma.head(k).asDiagonal() * r).squaredNorm() + sigma.tail(K - k).squaredNorm();
  return e / (static_cast<double>(model.observations()) * static_cast<double>(model.cell_count()));
}

SliceSet optimize_slices(const Model& model, const SliceGrams& g, int n, SliceObjective obj, const RidgeSettings& s) {
  if (n < 1 || n > merl::kThetaDBins) throw InputError("sphere mode: n = " + std::to_string(n) + " outside [1, 90]");
  std::vector<int> usable;
  for (int j = 0; j < merl::kThetaDBins; ++j)
    if (g.rows_per_slice[static_cast<std::size_t>(j)] > 0) usable.push_back(j);
  SliceSet best;
  auto value = [&](const std::vector<int>& sl) { return slice_objective(model, g, sl, obj, s); };
  while (static_cast<int>(best.slices.size()) < n) {
    double bv = std::numeric_limits<double>::infinity();
    int bj = -1;
    for (int j : usable) {
      if (std::find(best.slices.begin(), best.slices.end(), j) != best.slices.end()) continue;
      auto trial = best.slices;
      trial.push_back(j);
      const double v = value(trial);
      if (v < bv || bj < 0) bv = v, bj = j;
    }
    best.slices.push_back(bj);
    best.objective = bv;
  }
  for (bool improved = true; improved;) {
    improved = false;
    for (std::size_t p = 0; p < best.slices.size(); ++p)
      for (int j : usable) {
        if (std::find(best.slices.begin(), best.slices.end(), j) != best.slices.end()) continue;
        auto trial = best.slices;
        trial[p] = j;
        const double v = value(trial);
        if (v < best.objective * (1 - 1e-9)) best.slices = trial, best.objective = v, improved = true;
      }
  }
  std::sort(best.slices.begin(), best.slices.end());
  return best;
}

RidgeSettings choose_slice_settings(const Model& model, Pipeline) { return {model.components(), 40.0}; }

std::vector<Eigen::MatrixXd> slice_projections(const Model& model, const TestMaterial& t) {
  const Eigen::Index K = model.components();
  std::vector<Eigen::MatrixXd> b(merl::kThetaDBins, Eigen::MatrixXd::Zero(K, 3));
  for (std::size_t r = 0; r < model.cell_count(); ++r) {
    const int j = merl::cell_of(model.cells()[r]).theta_d;
    const Eigen::Map<const Eigen::VectorXf> q(model.q_row(r), K);
    for (int c = 0; c < 3; ++c)
      b[static_cast<std::size_t>(j)].col(c) +=
          q.cast<double>() * (double(t.mapped(static_cast<Eigen::Index>(r), c)) - model.mean()[r]);
  }
  return b;
}

Eigen::MatrixXd slice_coefficients(const Model& model, const SliceGrams& g, const std::vector<Eigen::MatrixXd>& b,
                                   const std::vector<int>& slices, const RidgeSettings& s) {
  const Eigen::Index k = std::min<Eigen::Index>(s.components, model.components());
  Eigen::MatrixXd gkk = summed(g, slices).topLeftCorner(k, k);
  gkk.diagonal().array() += s.eta;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(k, 3);
  for (int j : slices) rhs += b[static_cast<std::size_t>(j)].topRows(k);
  return gkk.llt().solve(rhs);
}

Eigen::Vector3d evaluate_slices(const Model& model, const SliceGrams& g, const std::vector<Eigen::MatrixXd>& b,
                                const TestMaterial& t, const std::vector<int>& slices, const RidgeSettings& s) {
  return mapped_rmse(model, t, slice_coefficients(model, g, b, slices, s));
}

}  // namespace brdf
