#include "two_lobe_fit.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>

#include "base/rng.h"
#include "brdf/merl_grid.h"

namespace fit_priors {
namespace a = brdf::analytic;
namespace zi = a::two_lobe_z;
namespace {

using Params = a::TwoLobeParams;
constexpr int kFitParams = a::kTwoLobeParams;
constexpr int kMaxIterations = 120;

// ln(f cw + eps) per cell and channel, channel-major, for the model at z.
void model_log(const Params& z, const FitCells& cells, double eps, Eigen::VectorXd& out) {
  const a::TwoLobe t = a::two_lobe_from_params(z);
  const std::size_t n = cells.cw.size();
  out.resize(static_cast<Eigen::Index>(3 * n));
  for (std::size_t i = 0; i < n; ++i) {
    const brdf::Rgb f = a::eval_two_lobe(t, cells.wi[i], cells.wo[i]);
    for (int c = 0; c < 3; ++c) out[static_cast<Eigen::Index>(c * n + i)] = std::log(std::max(f[c], 0.0) * cells.cw[i] + eps);
  }
}

Eigen::VectorXd target_log(const brdf::Material& m, const FitCells& cells, double eps) {
  const std::size_t n = cells.cw.size();
  std::vector<float> v(3 * n);
  m.decode(cells.index, v.data());
  Eigen::VectorXd t(static_cast<Eigen::Index>(3 * n));
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < n; ++i)
      t[static_cast<Eigen::Index>(c * n + i)] = std::log(std::max(double(v[c * n + i]), 0.0) * cells.cw[i] + eps);
  return t;
}

double rmse_of(const Eigen::VectorXd& r) {
  const Eigen::Index n = r.size() / 3;
  double s = 0;
  for (int c = 0; c < 3; ++c) s += std::sqrt(r.segment(c * n, n).squaredNorm() / static_cast<double>(n));
  return s / 3.0;
}

// Levenberg-Marquardt (Marquardt 1963: damping lambda diag(J^T J)) with a forward-difference Jacobian.
// Only the first `free` parameters move; the others stay as given.
FitResult levenberg_marquardt(Params z, const Eigen::VectorXd& target, const FitCells& cells, double eps, int free = kFitParams) {
  Eigen::VectorXd y, yp;
  model_log(z, cells, eps, y);
  Eigen::VectorXd r = y - target;
  double cost = r.squaredNorm();
  double lambda = 1e-2;
  Eigen::MatrixXd J(r.size(), kFitParams);
  for (int it = 0; it < kMaxIterations; ++it) {
    for (int k = 0; k < kFitParams; ++k) {
      if (k >= free) {
        J.col(k).setZero();
        continue;
      }
      Params zp = z;
      const double h = 1e-6 * std::max(1.0, std::abs(z[k]));
      zp[k] += h;
      model_log(zp, cells, eps, yp);
      J.col(k) = (yp - y) / h;
    }
    Eigen::MatrixXd JtJ = J.transpose() * J;
    Eigen::VectorXd g = J.transpose() * r;
    // Bounds by an active set: a parameter on its bound whose descent leads out of the box is held.
    for (int k = 0; k < kFitParams; ++k) {
      const a::ParamRange b = a::two_lobe_param_range(k);
      if (k >= free || (z[k] <= b.lo && g[k] > 0) || (z[k] >= b.hi && g[k] < 0)) {
        JtJ.row(k).setZero();
        JtJ.col(k).setZero();
        JtJ(k, k) = 1.0;
        g[k] = 0.0;
      }
    }
    bool improved = false, converged = false;
    for (int tries = 0; tries < 12 && !improved; ++tries) {
      Eigen::MatrixXd A = JtJ;
      for (int k = 0; k < kFitParams; ++k) A(k, k) += lambda * std::max(JtJ(k, k), 1e-9);
      const Eigen::VectorXd step = A.ldlt().solve(-g);
      Params zn = z;
      for (int k = 0; k < kFitParams; ++k) {
        const a::ParamRange b = a::two_lobe_param_range(k);
        zn[k] = std::clamp(z[k] + step[k], b.lo, b.hi);
      }
      model_log(zn, cells, eps, yp);
      const Eigen::VectorXd rn = yp - target;
      const double cn = rn.squaredNorm();
      if (std::isfinite(cn) && cn < cost) {
        const double gain = (cost - cn) / cost;
        z = zn, y = yp, r = rn, cost = cn;
        lambda = std::max(lambda / 3.0, 1e-9);
        improved = true;
        converged = gain < 1e-8;
      } else {
        lambda *= 4.0;
      }
    }
    if (!improved || converged) break;
  }
  FitResult out;
  out.z = z;
  out.rmse = rmse_of(r);
  return out;
}

double logit(double p) { return std::log(p / (1.0 - p)); }

// A start: diffuse from a low quantile, the sharp lobe's colour from the brightest cell.
Params start(const Eigen::VectorXd& target, const FitCells& cells, double eps, double alpha0, double alpha1,
             double gamma0, double gamma1) {
  const std::size_t n = cells.cw.size();
  Params z{};
  for (int c = 0; c < 3; ++c) {
    std::vector<double> f(n);
    for (std::size_t i = 0; i < n; ++i)
      f[i] = std::max((std::exp(target[static_cast<Eigen::Index>(c * n + i)]) - eps) / cells.cw[i], 1e-7);
    std::vector<double> sorted = f;
    std::nth_element(sorted.begin(), sorted.begin() + n / 5, sorted.end());
    const double diffuse = sorted[n / 5];
    const double peak = *std::max_element(f.begin(), f.end());
    z[zi::diffuse(c)] = std::log(std::max(std::numbers::pi * diffuse, 1e-6));
    const double spec = std::max(peak - diffuse, 1e-5);
    z[zi::lobe_colour(0, c)] = std::log(std::clamp(4 * std::numbers::pi * alpha0 * alpha0 * spec, 1e-6, 100.0));
    z[zi::lobe_colour(1, c)] = std::log(std::clamp(0.3 * 4 * std::numbers::pi * alpha1 * alpha1 * diffuse, 1e-6, 100.0));
  }
  z[zi::edge()] = logit(0.3);
  for (int j = 0; j < 2; ++j) {
    z[zi::cos_power(j)] = logit(0.9);
    z[zi::lobe_gain(j)] = std::log(4.0);
    z[zi::lobe_alpha(j)] = logit(((j == 0 ? alpha0 : alpha1) - a::kAlphaMin) / (a::kAlphaMax - a::kAlphaMin));
    z[zi::lobe_gamma(j)] = logit(((j == 0 ? gamma0 : gamma1) - 1.0 - a::kGammaMinusOneMin) / (a::kGammaMinusOneMax - a::kGammaMinusOneMin));
  }
  for (int k = 0; k < kFitParams; ++k) z[k] = std::clamp(z[k], a::two_lobe_param_range(k).lo, a::two_lobe_param_range(k).hi);
  return z;
}

}  // namespace

FitCells sample_cells(int count, std::uint64_t seed, double cos_clip) {
  const auto& valid = brdf::merl::horizon_valid_cells();
  brdf::Rng rng(seed);
  FitCells c;
  std::vector<std::uint32_t> pick;
  for (int i = 0; i < count; ++i) pick.push_back(valid[rng.below(valid.size())]);
  std::sort(pick.begin(), pick.end());
  pick.erase(std::unique(pick.begin(), pick.end()), pick.end());
  for (std::uint32_t idx : pick) {
    const brdf::merl::Cell cell = brdf::merl::cell_of(idx);
    const brdf::LightView lv = brdf::to_light_view(brdf::merl::cell_angles(cell));
    c.index.push_back(idx);
    c.wi.push_back(lv.light);
    c.wo.push_back(lv.view);
    c.cw.push_back(brdf::merl::cos_weight(cell, cos_clip));
  }
  return c;
}

double mapped_rmse(const brdf::Material& material, const a::TwoLobeParams& z, const FitCells& cells, double eps) {
  Eigen::VectorXd y;
  model_log(z, cells, eps, y);
  const Eigen::VectorXd t = target_log(material, cells, eps);
  return rmse_of(y - t);
}

FitResult fit_two_lobe(const brdf::Material& material, const FitCells& cells, double eps) {
  const Eigen::VectorXd target = target_log(material, cells, eps);
  struct Start {
    double a0, a1, g0, g1;
  };
  constexpr Start kStarts[] = {{0.003, 0.03, 2.0, 2.0}, {0.01, 0.08, 1.5, 2.0}, {0.03, 0.3, 2.0, 2.0},
                               {0.1, 0.5, 2.0, 4.0},   {0.005, 0.15, 1.2, 3.0}, {0.3, 0.8, 2.0, 2.0}, {0.002, 0.02, 1.1, 1.5}};
  // Every start twice: with the shape free, and with the shape held flat and the widths constant (the
  // family without them, whose parameters come first in z); the best flat fit then frees its shape. So
  // no fit is worse than the flat family's: with the shape free from the start, some materials ended in
  // worse optima (chrome-steel 0.288 -> 0.322, docs/model.md).
  constexpr int kFlatParams = a::two_lobe_z::shape_half(0);
  static_assert(kFlatParams + a::kShapeHalfKnots + a::kShapeDiffKnots + a::kWidthParams == kFitParams, "the shape's parameters must come last in z");
  FitResult best, flat;
  best.rmse = flat.rmse = INFINITY;
  for (const Start& s : kStarts) {
    const Params z0 = start(target, cells, eps, s.a0, s.a1, s.g0, s.g1);
    FitResult r = levenberg_marquardt(z0, target, cells, eps);
    if (r.rmse < best.rmse) best = r;
    FitResult f = levenberg_marquardt(z0, target, cells, eps, kFlatParams);
    if (f.rmse < flat.rmse) flat = f;
  }
  FitResult freed = levenberg_marquardt(flat.z, target, cells, eps);
  if (freed.rmse < best.rmse) best = freed;
  best.z = a::sharper_lobe_first(best.z);
  return best;
}

}  // namespace fit_priors
