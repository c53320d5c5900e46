#include "brdf/reconstruction.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "base/error.h"
#include "base/units.h"
#include "brdf/kernel_prior.h"
#include "brdf/mapping.h"
#include "brdf/settings_cv.h"

namespace brdf {
namespace {

// Rows of Q at the blends, first k columns, in double (n x k).
Eigen::MatrixXd q_rows(const Model& model, std::span<const RowBlend> rows, int k) {
  Eigen::MatrixXd a(static_cast<Eigen::Index>(rows.size()), k);
  for (std::size_t i = 0; i < rows.size(); ++i) a.row(static_cast<Eigen::Index>(i)) = model_point(model, rows[i], k).q;
  return a;
}

std::vector<int> candidate_components(int n, int k_max) {
  std::vector<int> c;
  for (int v : {n / 2, n, 3 * n / 2, 2 * n, 3 * n, 4 * n, 10, 20, 30, 40, 60, 80, 100, 150})
    if (v >= 1 && v <= k_max && std::find(c.begin(), c.end(), v) == c.end()) c.push_back(v);
  std::sort(c.begin(), c.end());
  return c;
}

std::vector<double> candidate_etas() {
  std::vector<double> e;
  for (int i = -6; i <= 8; ++i) e.push_back(std::pow(10.0, 0.5 * i));  // 1e-3 .. 1e4
  return e;
}

// Replay errors for one k and many etas at once, via the eigen-decomposition of A^T A.
std::vector<double> replay_errors(const Model& model, const Eigen::MatrixXd& a_full, int k,
                                  const std::vector<double>& etas) {
  const auto u = model.u();  // m x K
  const Eigen::Index K = a_full.cols(), m = u.rows();
  const Eigen::Map<const Eigen::VectorXd> sigma(model.sigma().data(), K);
  const Eigen::MatrixXd y = a_full * u.transpose();  // n x m: every training observation at the samples
  const Eigen::MatrixXd a = a_full.leftCols(k);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(a.transpose() * a);
  const Eigen::MatrixXd b = es.eigenvectors().transpose() * (a.transpose() * y);  // k x m, rotated
  const Eigen::MatrixXd uk = u.leftCols(k).transpose();                          // k x m
  const double tail = (sigma.tail(K - k).array().square().matrix().asDiagonal() *
                       u.rightCols(K - k).transpose().cwiseAbs2()).sum();
  const Eigen::VectorXd s2 = sigma.head(k).array().square();
  std::vector<double> out;
  for (double eta : etas) {
    const Eigen::VectorXd inv = (es.eigenvalues().array().max(0.0) + eta).inverse();
    const Eigen::MatrixXd c = es.eigenvectors() * (inv.asDiagonal() * b);
    const double in_model = (s2.asDiagonal() * (c - uk).cwiseAbs2()).sum();
    out.push_back((in_model + tail) / (static_cast<double>(m) * static_cast<double>(model.cell_count())));
  }
  return out;
}

// best: the chosen eta becomes the kernel prior's noise, on all components, unless k was fixed.
void use_kernel_prior(const Model& model, const ReconstructionOptions& o, RidgeSettings& s) {
  if (o.kernel_width <= 0 || o.components) return;
  s.components = model.components();
  s.kernel_width = o.kernel_width;
  s.kernel_exclude_material = o.exclude_material;
}

// U without one training material's rows (a held-out replay), or empty when none is left out: the
// kernel prior then uses the model's U in place, uncopied.
Eigen::MatrixXd centres_without(const Model& model, int exclude_material) {
  const auto u = model.u();
  if (exclude_material < 0 || 3 * exclude_material + 3 > u.rows()) return {};
  std::vector<Eigen::Index> keep;
  for (Eigen::Index j = 0; j < u.rows(); ++j)
    if (j / 3 != exclude_material) keep.push_back(j);
  return u(keep, Eigen::all);
}

}  // namespace

double replay_mse(const Model& model, std::span<const RowBlend> rows, const RidgeSettings& s) {
  const Eigen::MatrixXd a_full = q_rows(model, rows, model.components());
  return replay_errors(model, a_full, s.components, {s.eta}).front();
}

SettingsChoice choose_settings_cv(const Model& model, std::span<const RowBlend> rows, const ReconstructionOptions& o) {
  const int n = static_cast<int>(rows.size());
  const int k_max = model.components();
  SettingsChoice out;
  out.settings = {std::min(n, k_max), 40.0};  // the paper's
  if (o.pipeline == Pipeline::paper) {
    if (o.components) out.settings.components = std::clamp(*o.components, 1, k_max);
    if (o.eta) out.settings.eta = *o.eta;
    return out;
  }
  const auto folds = cv_folds(model);
  const std::vector<int> ks = o.components ? std::vector<int>{std::clamp(*o.components, 1, k_max)} : candidate_components(n, k_max);
  const std::vector<double> etas = o.eta ? std::vector<double>{*o.eta} : candidate_etas();
  if (folds->folds.empty()) {  // too few training materials to hold any out
    out.fallback = true;
    if (o.components) out.settings.components = ks.front();
    if (o.eta) out.settings.eta = etas.front();
    use_kernel_prior(model, o, out.settings);
    return out;
  }
  const auto errs = cv_errors(model, *folds, rows, ks, etas, o.misfit_sigma);
  double best_err = std::numeric_limits<double>::infinity();
  RidgeSettings best = out.settings;
  for (std::size_t a = 0; a < ks.size(); ++a)
    for (std::size_t e = 0; e < etas.size(); ++e)
      if (errs[a][e] < best_err) {
        best_err = errs[a][e];
        best = {ks[a], etas[e]};
      }
  const int paper_k[] = {out.settings.components};
  const double paper_eta[] = {40.0};
  out.paper_cv_rmse = cv_errors(model, *folds, rows, paper_k, paper_eta, o.misfit_sigma)[0][0];
  out.cv_rmse = best_err;
  if (o.components || o.eta || best_err <= (1.0 - o.cv_margin) * out.paper_cv_rmse) {
    out.settings = best;
  } else {
    out.fallback = true;
    out.cv_rmse = out.paper_cv_rmse;
  }
  use_kernel_prior(model, o, out.settings);
  return out;
}

RidgeSettings choose_settings(const Model& model, std::span<const RowBlend> rows, const ReconstructionOptions& o) {
  return choose_settings_cv(model, rows, o).settings;
}

Eigen::MatrixXd mapped_targets(const Model& model, std::span<const RowBlend> rows, std::span<const Rgb> rgb) {
  Eigen::MatrixXd y(static_cast<Eigen::Index>(rows.size()), 3);
  const double eps = model.mapping().eps;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const ModelPoint p = model_point(model, rows[i], 0);
    for (int c = 0; c < 3; ++c)
      y(static_cast<Eigen::Index>(i), c) = map_log_relative(rgb[i][c], p.reference, p.cos_weight, eps) - p.mean;
  }
  return y;
}

Reconstruction reconstruct_rows(const Model& model, std::span<const RowBlend> rows, const Eigen::MatrixXd& y,
                                const Eigen::MatrixXd* weights, const RidgeSettings& s, bool covariance) {
  const int k = s.components;
  const Eigen::Index n = static_cast<Eigen::Index>(rows.size());
  const Eigen::MatrixXd a = q_rows(model, rows, k);
  Reconstruction r;
  r.model_ = &model;
  r.settings_ = s;
  r.coef_.resize(k, 3);
  r.residuals_.resize(n, 3);
  if (s.kernel_width > 0) {
    if (k != model.components()) throw std::logic_error("reconstruct_rows: the kernel prior uses all components");
    const Eigen::MatrixXd without = centres_without(model, s.kernel_exclude_material);
    const Eigen::Ref<const Eigen::MatrixXd> centres =
        without.size() ? Eigen::Ref<const Eigen::MatrixXd>(without) : Eigen::Ref<const Eigen::MatrixXd>(model.u());
    Eigen::MatrixXd w;
    if (weights) w = weights->array().rowwise() / weights->colwise().mean().array();
    std::vector<KernelPosterior> p = kernel_posterior(a, centres, y, w, s.kernel_width, s.eta, covariance);
    for (int c = 0; c < 3; ++c) {
      r.coef_.col(c) = p[c].mean;
      r.residuals_.col(c) = a * p[c].mean - y.col(c);
      r.noise_var_(c) = s.eta / static_cast<double>(centres.rows());
      r.cov_[c] = std::move(p[c].cov);
    }
  } else {
    const Eigen::Map<const Eigen::VectorXd> sigma(model.sigma().data(), model.components());
    // Variance per cell of the components left out, per observation: the floor of the noise estimate.
    const double tail_var = sigma.tail(model.components() - k).squaredNorm() /
                            (static_cast<double>(model.observations()) * static_cast<double>(model.cell_count()));
    for (int c = 0; c < 3; ++c) {
      Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
      double unit_var = 1.0;  // noise variance of a sample of weight 1
      if (weights) {
        w = weights->col(c);
        const double mean_w = w.mean();
        w /= mean_w;
        unit_var = 1.0 / mean_w;
      }
      const Eigen::MatrixXd m = a.transpose() * w.asDiagonal() * a + s.eta * Eigen::MatrixXd::Identity(k, k);
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(m);
      r.coef_.col(c) = ldlt.solve(a.transpose() * w.asDiagonal() * y.col(c));
      r.residuals_.col(c) = a * r.coef_.col(c) - y.col(c);
      const Eigen::MatrixXd m_inv = ldlt.solve(Eigen::MatrixXd::Identity(k, k));
      if (!weights) {
        // trace(A M^-1 A^T) = trace(M^-1 A^T A): the k x k form beyond k samples.
        const double dof = n > k ? (m_inv * (a.transpose() * a)).trace() : (a * m_inv * a.transpose()).trace();
        const double resid = r.residuals_.col(c).squaredNorm();
        unit_var = n - dof > 0.5 ? resid / (n - dof) : 0.0;
        unit_var = std::max(unit_var, tail_var);
      }
      r.noise_var_(c) = unit_var;
      r.cov_[c] = unit_var * m_inv;
    }
  }
  r.coef_interleaved_.resize(static_cast<std::size_t>(3 * k));
  for (int j = 0; j < k; ++j)
    for (int c = 0; c < 3; ++c) r.coef_interleaved_[static_cast<std::size_t>(3 * j + c)] = static_cast<float>(r.coef_(j, c));
  r.rows_.assign(rows.begin(), rows.end());
  r.targets_ = y;
  if (weights) r.sample_variance_ = weights->cwiseInverse();
  return r;
}

Reconstruction reconstruction_from_coefficients(const Model& model, const RidgeSettings& s, const Eigen::MatrixXd& coef) {
  Reconstruction r;
  r.model_ = &model;
  r.settings_ = s;
  r.coef_ = coef;
  const int k = static_cast<int>(coef.rows());
  for (int c = 0; c < 3; ++c) r.cov_[c] = Eigen::MatrixXd::Zero(k, k);
  r.coef_interleaved_.resize(static_cast<std::size_t>(3 * k));
  for (int j = 0; j < k; ++j)
    for (int c = 0; c < 3; ++c) r.coef_interleaved_[static_cast<std::size_t>(3 * j + c)] = static_cast<float>(coef(j, c));
  return r;
}

namespace {

// A sample's direction above the horizon and its values finite and non-negative (sigma > 0); the
// sample's name in messages ("sample 3 (theta_h ..., theta_d ..., phi_d ... deg)").
std::string check_sample(const Sample& s, std::size_t i) {
  constexpr double deg = kDegPerRad;
  char where[160];
  std::snprintf(where, sizeof where, "sample %zu (theta_h %.4g, theta_d %.4g, phi_d %.4g deg)", i,
                s.direction.theta_h_rad * deg, s.direction.theta_d_rad * deg, s.direction.phi_d_rad * deg);
  if (!std::isfinite(s.direction.theta_h_rad) || !std::isfinite(s.direction.theta_d_rad) ||
      !std::isfinite(s.direction.phi_d_rad))
    throw InputError(std::string("sample ") + std::to_string(i) + ": non-finite direction");
  const CosPair cp = normal_cosines(s.direction);
  if (!(cp.cos_light > 0.0) || !(cp.cos_view > 0.0)) {
    char b[96];
    std::snprintf(b, sizeof b, ": below the horizon (cos theta_i %.4g, cos theta_o %.4g, both must be > 0)",
                  cp.cos_light, cp.cos_view);
    throw InputError(where + std::string(b));
  }
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(s.rgb[c]) || s.rgb[c] < 0.0)
      throw InputError(where + std::string(": rgb[") + std::to_string(c) + "] = " + std::to_string(s.rgb[c]) +
                       ", must be finite and >= 0");
    if (s.sigma && (!std::isfinite((*s.sigma)[c]) || (*s.sigma)[c] <= 0.0))
      throw InputError(where + std::string(": sigma[") + std::to_string(c) + "] = " +
                       std::to_string((*s.sigma)[c]) + ", must be finite and > 0");
  }
  return where;
}

}  // namespace

Reconstruction reconstruct(const Model& model, std::span<const Sample> samples, const ReconstructionOptions& o) {
  if (samples.empty()) throw InputError("no samples to reconstruct from");
  if (samples.size() > kMaxReconstructionSamples)
    throw InputError(std::to_string(samples.size()) + " samples, at most " + std::to_string(kMaxReconstructionSamples) +
                     " in one reconstruction");
  std::vector<RowBlend> rows;
  std::vector<Rgb> rgb;
  Eigen::MatrixXd weights = Eigen::MatrixXd::Ones(static_cast<Eigen::Index>(samples.size()), 3);
  bool any_sigma = false, all_sigma = true;
  const double eps = model.mapping().eps;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    const std::string where = check_sample(s, i);
    const auto blend = blend_rows(model, s.direction);
    if (!blend) throw InputError(where + ": no model cell near this direction");
    rows.push_back(*blend);
    rgb.push_back(s.rgb);
    any_sigma |= s.sigma.has_value();
    all_sigma &= s.sigma.has_value();
    if (s.sigma) {
      const ModelPoint p = model_point(model, *blend, 0);
      for (int c = 0; c < 3; ++c) {
        // Delta method: d/d rho of ln(rho cw + eps) = cw / (rho cw + eps).
        const double sx = (*s.sigma)[c] * p.cos_weight / (s.rgb[c] * p.cos_weight + eps);
        weights(static_cast<Eigen::Index>(i), c) = 1.0 / (sx * sx);
      }
    }
  }
  if (any_sigma && !all_sigma) throw InputError("either every sample has a sigma or none has");
  const Eigen::MatrixXd y = mapped_targets(model, rows, rgb);
  // `weights` are the inverse noise variances (the outlier check and sample_variance() keep them); the
  // fit's weights add the misfit: 1 / (sigma_x^2 + tau^2).
  const double tau2 = o.misfit_sigma * o.misfit_sigma;
  const Eigen::MatrixXd fit_weights = (weights.cwiseInverse().array() + tau2).inverse().matrix();
  const auto noise_only = [&](Reconstruction& r, const Eigen::MatrixXd& w) {
    if (all_sigma) r.sample_variance_ = w.cwiseInverse();
  };
  OutlierCheck check;
  if (o.reject_outliers) check = find_outliers(model, rows, y, all_sigma ? &weights : nullptr, o.outliers);
  if (check.rejected.empty()) {
    Reconstruction r =
        reconstruct_rows(model, rows, y, all_sigma ? &fit_weights : nullptr, choose_settings(model, rows, o), o.covariance);
    noise_only(r, weights);
    r.outlier_scores_ = std::move(check.scores);
    return r;
  }
  std::vector<bool> out(rows.size(), false);
  for (const auto& x : check.rejected) out[static_cast<std::size_t>(x.index)] = true;
  std::vector<RowBlend> kept_rows;
  std::vector<Eigen::Index> kept;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (!out[i]) {
      kept_rows.push_back(rows[i]);
      kept.push_back(static_cast<Eigen::Index>(i));
    }
  const Eigen::MatrixXd ky = y(kept, Eigen::all);
  const Eigen::MatrixXd kw = weights(kept, Eigen::all), kfw = fit_weights(kept, Eigen::all);
  Reconstruction r =
      reconstruct_rows(model, kept_rows, ky, all_sigma ? &kfw : nullptr, choose_settings(model, kept_rows, o), o.covariance);
  noise_only(r, kw);
  r.rejected_ = std::move(check.rejected);
  r.outlier_scores_ = std::move(check.scores);
  return r;
}

namespace {

// Mapped value and interpolated reference / cosine weight at a blend, in one pass over the corner rows.
struct PointValue {
  Rgb x{0, 0, 0};
  double reference = 0, cos_weight = 0;
};

PointValue point_value(const Model& model, const RowBlend& blend, const float* coef3, int k) {
  PointValue v;
  for (int i = 0; i < blend.count; ++i) {
    const std::size_t r = static_cast<std::size_t>(blend.rows[i]);
    const float* q = model.q_row(r);
    float d0 = 0, d1 = 0, d2 = 0;
    for (int j = 0; j < k; ++j) {
      d0 += q[j] * coef3[3 * j];
      d1 += q[j] * coef3[3 * j + 1];
      d2 += q[j] * coef3[3 * j + 2];
    }
    const double w = blend.weights[i], mu = model.mean()[r];
    v.x[0] += w * (d0 + mu);
    v.x[1] += w * (d1 + mu);
    v.x[2] += w * (d2 + mu);
    v.reference += w * model.reference()[r];
    v.cos_weight += w * model.cos_weight()[r];
  }
  return v;
}

}  // namespace

Rgb Reconstruction::mapped(const HalfDiff& hd) const {
  const auto blend = blend_rows(*model_, hd);
  if (!blend) return {std::nan(""), std::nan(""), std::nan("")};
  return point_value(*model_, *blend, coef_interleaved_.data(), settings_.components).x;
}

Rgb Reconstruction::eval(const HalfDiff& hd) const {
  const auto blend = blend_rows(*model_, hd);
  if (!blend) return {0, 0, 0};
  const PointValue p = point_value(*model_, *blend, coef_interleaved_.data(), settings_.components);
  Rgb f;
  for (int c = 0; c < 3; ++c) f[c] = unmap_log_relative(p.x[c], p.reference, p.cos_weight, model_->mapping().eps);
  return f;
}

double Reconstruction::mapped_at_row(std::size_t row, int channel) const {
  const float* q = model_->q_row(row);
  double dot = 0;
  for (int j = 0; j < settings_.components; ++j) dot += q[j] * coef_(j, channel);
  return dot + model_->mean()[row];
}

Rgb Reconstruction::mapped_sigma(const HalfDiff& hd) const {
  if (cov_[0].size() == 0) throw std::logic_error("mapped_sigma: reconstructed without its covariance");
  const auto blend = blend_rows(*model_, hd);
  if (!blend) return {std::nan(""), std::nan(""), std::nan("")};
  const Eigen::VectorXd q = model_point(*model_, *blend, settings_.components).q;
  return {std::sqrt(q.dot(cov_[0] * q)), std::sqrt(q.dot(cov_[1] * q)), std::sqrt(q.dot(cov_[2] * q))};
}

void Reconstruction::mapped_volume(int channel, float* out) const {
  const Eigen::Index p = static_cast<Eigen::Index>(model_->cell_count()), K = model_->components();
  const int k = settings_.components;
  const Eigen::Map<const RowMatrixXf, 0, Eigen::OuterStride<>> q(model_->q_row(0), p, k, Eigen::OuterStride<>(K));
  Eigen::Map<Eigen::VectorXf> x(out, p);
  x.noalias() = q * coef_.col(channel).cast<float>();
  x += Eigen::Map<const Eigen::VectorXf>(model_->mean().data(), p);
}

void Reconstruction::volume(float* out) const {
  const Eigen::Index p = static_cast<Eigen::Index>(model_->cell_count()), K = model_->components();
  const int k = settings_.components;
  const float eps = static_cast<float>(model_->mapping().eps);
  const Eigen::Matrix<float, Eigen::Dynamic, 3> c = coef_.cast<float>();
  constexpr Eigen::Index kBlock = 16384;
  const long blocks = static_cast<long>((p + kBlock - 1) / kBlock);
#pragma omp parallel
  {
    Eigen::Matrix<float, Eigen::Dynamic, 3> x(kBlock, 3);
#pragma omp for schedule(static)
    for (long b = 0; b < blocks; ++b) {
      const Eigen::Index r0 = b * kBlock, rows = std::min(kBlock, p - r0);
      const Eigen::Map<const RowMatrixXf, 0, Eigen::OuterStride<>> q(model_->q_row(static_cast<std::size_t>(r0)), rows,
                                                                      k, Eigen::OuterStride<>(K));
      x.topRows(rows).noalias() = q * c;
      const Eigen::Map<const Eigen::ArrayXf> mu(model_->mean().data() + r0, rows);
      const Eigen::Map<const Eigen::ArrayXf> ref(model_->reference().data() + r0, rows);
      const Eigen::Map<const Eigen::ArrayXf> cw(model_->cos_weight().data() + r0, rows);
      for (int ch = 0; ch < 3; ++ch) {
        Eigen::Map<Eigen::ArrayXf> o(out + ch * p + r0, rows);
        o = (((x.col(ch).head(rows).array() + mu).exp() * (ref * cw + eps) - eps) / cw).max(0.0f);  // eq. 1 inverted
      }
    }
  }
}

MerlTable Reconstruction::to_merl_table() const {
  MerlTable t;  // every cell -1 (below the horizon) until set
  const std::size_t p = model_->cell_count();
  std::vector<float> f(3 * p);
  volume(f.data());
  for (int c = 0; c < 3; ++c)
    for (std::size_t r = 0; r < p; ++r) {
      const float v = f[c * p + r];
      if (!std::isfinite(v)) {
        const merl::Cell cell = merl::cell_of(model_->cells()[r]);
        throw InputError("the reconstruction is not finite (" + std::to_string(v) + " at cell [" + std::to_string(cell.theta_h) +
                         ", " + std::to_string(cell.theta_d) + ", " + std::to_string(cell.phi_d) +
                         "]): the samples lie far outside what the model can represent (check their values and units), "
                         "or --eta / --components extrapolate too far");
      }
      t.set_fr(c, model_->cells()[r], v);
    }
  return t;
}

Rgb Reconstruction::albedo(double theta_i_rad) const {
  const Eigen::Vector3d wi(std::sin(theta_i_rad), 0.0, std::cos(theta_i_rad));
  constexpr int kTheta = 90, kPhi = 180;
  const double dt = std::numbers::pi / 2 / kTheta, dp = 2 * std::numbers::pi / kPhi;
  Rgb a{0, 0, 0};
  for (int i = 0; i < kTheta; ++i) {
    const double t = (i + 0.5) * dt;
    for (int j = 0; j < kPhi; ++j) {
      const double ph = (j + 0.5) * dp;
      const Eigen::Vector3d wo(std::sin(t) * std::cos(ph), std::sin(t) * std::sin(ph), std::cos(t));
      const Rgb f = eval(from_light_view(wi, wo).hd);
      for (int c = 0; c < 3; ++c) a[c] += f[c] * std::cos(t) * std::sin(t) * dt * dp;
    }
  }
  return a;
}

}  // namespace brdf

namespace brdf {

void check_soft_specular_set(const Model& joint, const Model& soft, const Model& specular) {
  const std::string set = joint.path().string() + ", " + soft.path().string() + " and " + specular.path().string();
  const auto bad = [&](const Model& m, const std::string& what) {
    return InputError("soft/specular models " + set + " are not one training: " + m.path().string() + " " + what +
                      " (train them together: brdf train --split soft-specular)");
  };
  for (const auto& [m, role] : {std::pair{&joint, "all"}, std::pair{&soft, "soft"}, std::pair{&specular, "specular"}})
    if (m->info().role != role) throw bad(*m, "has role \"" + m->info().role + "\", expected \"" + role + "\"");
  const SoftSpecularRule& rule = joint.info().split_rule;
  // Each material of the joint training, in its order, went to the soft or the specular model by its
  // peak ratio against the joint's rule (tools/brdf/cmd_train.cpp); both keep the joint's ratio.
  std::size_t next[2] = {0, 0};
  for (const Model* m : {&soft, &specular}) {
    if (m->mapping().eps != joint.mapping().eps || m->mapping().cos_clip != joint.mapping().cos_clip)
      throw bad(*m, "maps with eps " + std::to_string(m->mapping().eps) + ", cos clip " + std::to_string(m->mapping().cos_clip) +
                    ", the joint model with " + std::to_string(joint.mapping().eps) + ", " + std::to_string(joint.mapping().cos_clip));
    const SoftSpecularRule& r = m->info().split_rule;
    const auto same = [](const HalfDiff& a, const HalfDiff& b) {
      return a.theta_h_rad == b.theta_h_rad && a.theta_d_rad == b.theta_d_rad && a.phi_d_rad == b.phi_d_rad;
    };
    if (r.threshold != rule.threshold || !same(r.in_peak, rule.in_peak) || !same(r.out_of_peak, rule.out_of_peak))
      throw bad(*m, "records another soft/specular rule (threshold " + std::to_string(r.threshold) + ") than the joint model (" +
                        std::to_string(rule.threshold) + ")");
    if (m->info().source != joint.info().source)
      throw bad(*m, "comes from \"" + m->info().source + "\", the joint model from \"" + joint.info().source + "\"");
  }
  const ModelInfo& j = joint.info();
  for (std::size_t t = 0; t < j.materials.size(); ++t) {
    const int part = rule.is_specular(j.peak_ratio[t]) ? 1 : 0;
    const ModelInfo& p = (part ? specular : soft).info();
    std::size_t& i = next[part];
    if (i >= p.materials.size() || p.materials[i] != j.materials[t] || p.peak_ratio[i] != j.peak_ratio[t])
      throw bad(part ? specular : soft, "lacks training material \"" + j.materials[t] + "\" (peak ratio " +
                                            std::to_string(j.peak_ratio[t]) + ") of the joint model at its place " + std::to_string(i));
    ++i;
  }
  for (int part = 0; part < 2; ++part) {
    const Model& m = part ? specular : soft;
    if (next[part] != m.info().materials.size())
      throw bad(m, "has training material \"" + m.info().materials[next[part]] + "\" the joint model does not split to it");
  }
}

SplitReconstruction reconstruct_soft_specular(const Model& joint, const Model& soft, const Model& specular,
                                              std::span<const Sample> samples, const ReconstructionOptions& o) {
  check_soft_specular_set(joint, soft, specular);
  const Reconstruction first = reconstruct(joint, samples, o);
  const SoftSpecularRule& rule = joint.info().split_rule;
  const double ratio = rule.ratio(first.eval(rule.in_peak), first.eval(rule.out_of_peak));
  const bool spec = rule.is_specular(ratio);
  return {reconstruct(spec ? specular : soft, samples, o), spec ? "specular" : "soft", ratio};
}

}  // namespace brdf
