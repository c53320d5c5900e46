#include "qc/prediction.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "base/error.h"
#include "base/rng.h"
#include "brdf/instrument_geometry.h"
#include "brdf/mapping.h"
#include "brdf/model_lookup.h"
#include "qc/posterior_precision.h"

namespace brdf::qc {

Predictor::Predictor(const Model& model, const Design& design) : model_(&model), design_(&design) {
  const auto& dirs = design.directions();
  const Eigen::Index m = static_cast<Eigen::Index>(dirs.size()), K = model.components();
  g_.setZero(m, K);
  mean_.setZero(m);
  ref_.setZero(m);
  cw_.setOnes(m);
  valid_.assign(dirs.size(), false);
  for (Eigen::Index i = 0; i < m; ++i) {
    const auto blend = blend_rows(model, dirs[static_cast<std::size_t>(i)]);
    if (!blend) {
      if (static_cast<std::size_t>(i) < kAspecularDeg.size())
        throw InputError("model " + model.path().string() + ": no cell near the colour geometry at aspecular " +
                         std::to_string(static_cast<int>(kAspecularDeg[static_cast<std::size_t>(i)])) + " deg");
      continue;
    }
    const ModelPoint p = model_point(model, *blend, static_cast<int>(K));
    g_.row(i) = p.q.transpose();
    mean_(i) = p.mean;
    ref_(i) = p.reference;
    cw_(i) = p.cos_weight;
    valid_[static_cast<std::size_t>(i)] = true;
  }
  // The prior from the training materials, component by component.
  const auto u = model.u();
  const Eigen::Index materials = model.observations() / 3;
  prior_mean_.setZero(3 * K);
  prior_precision_.setZero(3 * K, 3 * K);
  for (Eigen::Index j = 0; j < K; ++j) {
    Eigen::MatrixXd x(materials, 3);
    for (Eigen::Index t = 0; t < materials; ++t)
      for (int c = 0; c < 3; ++c) x(t, c) = u(3 * t + c, j);
    const Eigen::RowVector3d mean = x.colwise().mean();
    const Eigen::MatrixXd centred = x.rowwise() - mean;
    Eigen::Matrix3d cov = centred.transpose() * centred / static_cast<double>(materials);
    cov += 0.01 * cov.trace() / 3 * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d inv = cov.inverse();
    for (int c = 0; c < 3; ++c) {
      prior_mean_(c * K + j) = mean(c);
      for (int d = 0; d < 3; ++d) prior_precision_(c * K + j, d * K + j) = inv(c, d);
    }
  }
}

Figures Predictor::figures(const Eigen::MatrixXd& coef) const { return figures_each(coef).front(); }

std::vector<Figures> Predictor::figures_each(const Eigen::MatrixXd& coefs) const {
  assert(coefs.cols() % 3 == 0 && coefs.cols() > 0);
  const Eigen::MatrixXd x = g_.leftCols(coefs.rows()) * coefs;
  const double eps = model_->mapping().eps;
  std::vector<Figures> out;
  out.reserve(static_cast<std::size_t>(coefs.cols() / 3));
  std::vector<Rgb> f(valid_.size());
  for (Eigen::Index set = 0; set < coefs.cols() / 3; ++set) {
    for (std::size_t i = 0; i < f.size(); ++i) {
      const Eigen::Index r = static_cast<Eigen::Index>(i);
      for (int c = 0; c < 3; ++c)
        f[i][c] = valid_[i] ? unmap_log_relative(x(r, 3 * set + c) + mean_(r), ref_(r), cw_(r), eps) : std::nan("");
    }
    out.push_back(design_->figures(f));
  }
  return out;
}

Ensemble ensemble(const Predictor& p, const Reconstruction& r, const PosteriorOptions& o) {
  const Model& model = p.model();
  const Eigen::Index K = model.components(), n = static_cast<Eigen::Index>(r.rows().size());
  Eigen::MatrixXd a(n, K);
  for (Eigen::Index i = 0; i < n; ++i)
    a.row(i) = model_point(model, r.rows()[static_cast<std::size_t>(i)], static_cast<int>(K)).q.transpose();
  const double sr2 = o.model_residual * o.model_residual;
  Eigen::VectorXd b = p.prior_precision() * p.prior_mean();
  Eigen::MatrixXd noise_sd = Eigen::MatrixXd::Zero(n, 3), d_inv(n, 3);
  if (r.sample_variance()) noise_sd = r.sample_variance()->cwiseSqrt();
  for (int ch = 0; ch < 3; ++ch) {
    d_inv.col(ch) = (noise_sd.col(ch).array().square() + sr2).inverse().matrix();
    b.segment(ch * K, K) += a.transpose() * (d_inv.col(ch).asDiagonal() * r.targets().col(ch));
  }
  const PosteriorPrecision precision(p.prior_precision(), a, d_inv);
  const Eigen::VectorXd mean = precision.solve(b);
  // Lambda's square root per component: its 3 x 3 block across the channels, L_j L_j^T = Lambda_j.
  std::vector<Eigen::Matrix3d> prior_root(static_cast<std::size_t>(K));
  for (Eigen::Index j = 0; j < K; ++j) {
    Eigen::Matrix3d block;
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 3; ++d) block(c, d) = p.prior_precision()(c * K + j, d * K + j);
    prior_root[static_cast<std::size_t>(j)] = block.llt().matrixL();
  }
  // Each kept row's index among the samples given to reconstruct() (the outliers it left out skipped).
  std::vector<std::uint64_t> sample_index;
  for (std::uint64_t i = 0; sample_index.size() < static_cast<std::size_t>(n); ++i)
    if (std::none_of(r.rejected().begin(), r.rejected().end(), [&](const OutlierScore& x) { return static_cast<std::uint64_t>(x.index) == i; }))
      sample_index.push_back(i);
  Ensemble e;
  e.estimate = p.figures(r);
  const int members = o.members;
  Rng prior_rng(o.seed), noise_rng(o.seed ^ (0xD1B54A32D192ED03ull * (o.noise_stream + 1)));
  // z = z_shared + lambda z_own, the own draws keyed by the scan's stream (two scans' are independent).
  assert(o.difference_scale >= 0);
  const double lambda = o.difference_scale;
  const std::uint64_t own_key = 0x94D049BB133111EBull * (o.noise_stream + 1);
  Rng own_prior_rng(o.seed ^ own_key);
  const auto with_own = [lambda](double shared_z, Rng& own_rng) { return lambda > 0 ? shared_z + lambda * standard_normal(own_rng) : shared_z; };
  // Column m of W is member m's w; of V, its per-sample terms D^-1 (s o z_noise + s_r z_model), channel c
  // in rows c n .. c n + n - 1. Each random stream is drawn in the same order as one member at a time.
  Eigen::MatrixXd w(3 * K, members), v(3 * n, members);
  for (int m = 0; m < members; ++m) {
    // u = u_post + P^-1 w,  w = A^T D^-1 (s o z_noise + s_r z_model) + L_Lambda z_prior (per channel):
    // Cov(w) = A^T D^-1 (s^2 + s_r^2) D^-1 A + Lambda = P, so Cov(u) = P^-1, the posterior covariance.
    for (Eigen::Index j = 0; j < K; ++j) {
      Eigen::Vector3d z;
      for (int c = 0; c < 3; ++c) z(c) = with_own(standard_normal(prior_rng), own_prior_rng);
      const Eigen::Vector3d lz = prior_root[static_cast<std::size_t>(j)] * z;
      for (int c = 0; c < 3; ++c) w(c * K + j, m) = lz(c);
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      // What the model misses at a direction is the material's: keyed by the sample's place in the plan,
      // so two scans of one material along one plan share it there (a model cell would not do: the
      // measured directions of two scans differ by the gantry's pose noise, across cell boundaries).
      const std::uint64_t key = o.seed ^ (0x9E3779B97F4A7C15ull * (sample_index[static_cast<std::size_t>(i)] + 1)) ^
                                (0xBF58476D1CE4E5B9ull * static_cast<std::uint64_t>(m + 1));
      Rng model_rng(key), own_model_rng(key ^ own_key);
      for (int c = 0; c < 3; ++c) {
        const double noise = o.draw_noise ? noise_sd(i, c) * standard_normal(noise_rng) : 0.0;
        v(c * n + i, m) = d_inv(i, c) * (noise + o.model_residual * with_own(standard_normal(model_rng), own_model_rng));
      }
    }
  }
  for (int c = 0; c < 3; ++c) w.middleRows(c * K, K).noalias() += a.transpose() * v.middleRows(c * n, n);
  // All members' solves and figures in one product each (BLAS-3), not one member at a time.
  const Eigen::MatrixXd draws = precision.solve(w).colwise() + mean;
  Eigen::MatrixXd coefs(K, 3 * members);
  for (int m = 0; m < members; ++m)
    for (int c = 0; c < 3; ++c) coefs.col(3 * m + c) = draws.col(m).segment(c * K, K);
  if (members > 0) e.members = p.figures_each(coefs);
  return e;
}

Ensemble exact_ensemble(const Figures& f, std::size_t members) {
  return {f, std::vector<Figures>(members, f)};
}

}  // namespace brdf::qc
