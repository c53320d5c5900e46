#include "brdf/directions.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Eigenvalues>

#include "base/error.h"
#include "base/rng.h"
#include "brdf/replay_objective.h"

namespace brdf {

double condition_number(const Model& model, std::span<const std::int32_t> rows, int cols) {
  const Eigen::Index n = static_cast<Eigen::Index>(rows.size());
  if (n == 1) {
    const Eigen::Map<const Eigen::VectorXf> q(model.q_row(static_cast<std::size_t>(rows[0])), model.components());
    const double norm = q.cast<double>().norm();
    return norm > 0 ? 1.0 / norm : std::numeric_limits<double>::infinity();
  }
  Eigen::MatrixXd a(n, cols);
  for (Eigen::Index i = 0; i < n; ++i)
    a.row(i) = Eigen::Map<const Eigen::RowVectorXf>(model.q_row(static_cast<std::size_t>(rows[i])), cols).cast<double>();
  // kappa^2 = lambda_max / lambda_min of the Gram matrix (cols x cols, cols <= n).
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(a.transpose() * a, Eigen::EigenvaluesOnly);
  const double lmin = es.eigenvalues()(0), lmax = es.eigenvalues()(cols - 1);
  if (!(lmin > lmax * 1e-15)) return std::numeric_limits<double>::infinity();
  return std::sqrt(lmax / lmin);
}

std::vector<std::int32_t> allowed_rows(const Model& model, const std::vector<std::uint8_t>* mask, int n) {
  std::vector<std::int32_t> rows;
  if (mask && mask->size() != merl::kCells)
    throw InputError("mask has " + std::to_string(mask->size()) + " bytes, expected 1458000 (one per MERL cell)");
  for (std::size_t r = 0; r < model.cell_count(); ++r)
    if (!mask || (*mask)[model.cells()[r]]) rows.push_back(static_cast<std::int32_t>(r));
  if (static_cast<int>(rows.size()) < n)
    throw InputError("the mask allows " + std::to_string(rows.size()) + " model cells, fewer than n = " + std::to_string(n));
  return rows;
}

namespace {

// The row of largest norm among `allowed`, the paper's leverage point (ties to the lower row).
std::int32_t leverage_row(const Model& model, const std::vector<std::int32_t>& allowed) {
  double best = -1;
  std::int32_t arg = allowed.front();
  for (std::int32_t r : allowed) {
    const double v =
        Eigen::Map<const Eigen::VectorXf>(model.q_row(static_cast<std::size_t>(r)), model.components()).squaredNorm();
    if (v > best) best = v, arg = r;
  }
  return arg;
}

struct Search {
  const Model& model;
  const OptimizerOptions& o;
  const std::vector<std::int32_t>& allowed;
  std::vector<char> allowed_row;  // by model row
  std::int32_t leverage = -1;
  mutable long evaluations = 0;   // per restart (each restart has its own Search copy's counter)

  int cols(std::size_t n) const { return static_cast<int>(std::min<std::size_t>(n, model.components())); }
  RidgeSettings ridge(std::size_t n) const {
    RidgeSettings s = o.ridge;
    if (s.components <= 0) s.components = cols(n);
    return s;
  }
  double kappa(const std::vector<std::int32_t>& rows) const {
    ++evaluations;
    if (o.objective == Objective::condition_number) return condition_number(model, rows, cols(rows.size()));
    return replay_objective(model, rows, ridge(rows.size()));
  }

  // The objective of a fixed base plus one row, for many rows: the replay objective through its
  // bordered form (ReplayBorder), the condition number directly.
  struct Extension {
    const Search& s;
    std::vector<std::int32_t> rows;  // base, then one slot for the added row
    std::optional<ReplayBorder> border;
    Extension(const Search& search, std::vector<std::int32_t> base) : s(search), rows(std::move(base)) {
      if (s.o.objective == Objective::replay) border.emplace(s.model, rows, s.ridge(rows.size() + 1));
      rows.push_back(-1);
    }
    bool holds(std::int32_t r) const { return std::find(rows.begin(), rows.end() - 1, r) != rows.end() - 1; }
    double value(std::int32_t r) {
      if (!border) {
        rows.back() = r;
        return s.kappa(rows);
      }
      ++s.evaluations;
      return border->with(r);
    }
  };

  // Neighbour of a model row along one axis, or -1 (outside the grid, the model or the mask).
  std::int32_t neighbour(std::int32_t row, int axis, int step) const {
    merl::Cell c = merl::cell_of(model.cells()[static_cast<std::size_t>(row)]);
    if (axis == 0) c.theta_h += step;
    if (axis == 1) c.theta_d += step;
    if (axis == 2) c.phi_d = ((c.phi_d + step) % merl::kPhiDBins + merl::kPhiDBins) % merl::kPhiDBins;
    if (c.theta_h < 0 || c.theta_h >= merl::kThetaHBins || c.theta_d < 0 || c.theta_d >= merl::kThetaDBins) return -1;
    const std::int32_t r = model.row_of_cell(merl::linear_index(c));
    return (r >= 0 && allowed_row[static_cast<std::size_t>(r)]) ? r : -1;
  }

  // 2. Greedy addition from random candidates.
  void grow(std::vector<std::int32_t>& sel, Rng& rng) const {
    while (static_cast<int>(sel.size()) < o.n) {
      Extension ext(*this, sel);
      double best = std::numeric_limits<double>::infinity();
      std::int32_t arg = -1;
      for (int c = 0; c < o.candidates; ++c) {
        const std::int32_t r = allowed[rng.below(allowed.size())];
        if (ext.holds(r)) continue;
        const double k = ext.value(r);
        if (k < best || arg < 0) best = k, arg = r;
      }
      if (arg < 0) arg = allowed[rng.below(allowed.size())];
      sel.push_back(arg);
    }
  }

  // 3. One sweep of local moves: each point in turn to its best neighbour at `step`, or kept.
  double sweep(std::vector<std::int32_t>& sel, double cur, int step) const {
    for (std::size_t p = 0; p < sel.size(); ++p) {
      const std::int32_t orig = sel[p];
      std::vector<std::int32_t> others = sel;
      others.erase(others.begin() + static_cast<std::ptrdiff_t>(p));
      Extension ext(*this, std::move(others));
      std::int32_t best_r = orig;
      double best_k = cur;
      for (int axis = 0; axis < 3; ++axis)
        for (int sign : {-1, 1}) {
          const std::int32_t r = neighbour(orig, axis, sign * step);
          if (r < 0 || r == orig || ext.holds(r)) continue;  // never merge
          const double k = ext.value(r);
          if (k < best_k) best_k = k, best_r = r;
        }
      sel[p] = best_r;
      cur = best_k;
    }
    return cur;
  }

  std::pair<std::vector<std::int32_t>, double> run(int restart) const {
    Rng rng(o.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(restart) + 1);
    std::vector<std::int32_t> sel{leverage};  // 1. Leverage: the allowed row of largest norm.
    grow(sel, rng);
    double cur = kappa(sel);
    for (int step : {3, 1}) {
      int small_gains = 0;
      while (small_gains < 3) {
        const double before = cur;
        cur = sweep(sel, cur, step);
        const double gain = (before - cur) / before;
        small_gains = gain < o.min_relative_gain ? small_gains + 1 : 0;
        if (!std::isfinite(cur)) break;
      }
    }
    return {sel, kappa(sel)};  // the final value in the direct form, whatever the search used
  }
};

}  // namespace

DirectionSet optimize_directions(const Model& model, const OptimizerOptions& o) {
  if (o.n < 1 || o.n > 1000) throw InputError("n = " + std::to_string(o.n) + " outside [1, 1000]");
  if (o.restarts < 1) throw InputError("restarts must be >= 1, got " + std::to_string(o.restarts));
  if (o.candidates < 1) throw InputError("candidates must be >= 1, got " + std::to_string(o.candidates));
  const std::vector<std::int32_t> allowed = allowed_rows(model, o.mask, o.n);
  Search s{model, o, allowed, std::vector<char>(model.cell_count(), 0), leverage_row(model, allowed)};
  for (std::int32_t r : allowed) s.allowed_row[static_cast<std::size_t>(r)] = 1;

  std::vector<std::pair<std::vector<std::int32_t>, double>> results(static_cast<std::size_t>(o.restarts));
  std::vector<long> evals(static_cast<std::size_t>(o.restarts), 0);
  std::atomic<bool> stop{false};
  std::atomic<int> ended{0};
#pragma omp parallel for schedule(dynamic, 1)
  for (int r = 0; r < o.restarts; ++r) {
    if (stop || (o.cancelled && o.cancelled())) {
      stop = true;
      continue;
    }
    Search local = s;
    results[static_cast<std::size_t>(r)] = local.run(r);
    evals[static_cast<std::size_t>(r)] = local.evaluations;
    if (o.on_restart) o.on_restart(++ended, o.restarts);
  }

  if (stop) throw Cancelled("optimising the directions: cancelled");
  DirectionSet out;
  out.components_used = s.cols(static_cast<std::size_t>(o.n));
  out.objective = std::numeric_limits<double>::infinity();
  for (int r = 0; r < o.restarts; ++r) {
    const auto& [rows, k] = results[static_cast<std::size_t>(r)];
    out.restart_objective.push_back(k);
    if (k < out.objective || out.restart < 0) {
      out.objective = k;
      out.rows = rows;
      out.restart = r;
    }
  }
  out.condition_number = condition_number(model, out.rows, out.components_used);
  for (long e : evals) out.evaluations += e;
  return out;
}

DirectionSet random_swap_directions(const Model& model, const OptimizerOptions& o, long evaluations) {
  const std::vector<std::int32_t> allowed = allowed_rows(model, o.mask, o.n);
  Search s{model, o, allowed, std::vector<char>(model.cell_count(), 0)};
  Rng rng(o.seed * 0xD1B54A32D192ED03ull + 17);
  std::vector<std::int32_t> sel;
  while (static_cast<int>(sel.size()) < o.n) {
    const std::int32_t r = allowed[rng.below(allowed.size())];
    if (std::find(sel.begin(), sel.end(), r) == sel.end()) sel.push_back(r);
  }
  double cur = s.kappa(sel);
  while (s.evaluations < evaluations) {
    const std::size_t p = rng.below(sel.size());
    const std::int32_t r = allowed[rng.below(allowed.size())];
    if (std::find(sel.begin(), sel.end(), r) != sel.end()) continue;
    const std::int32_t old = sel[p];
    sel[p] = r;
    const double k = s.kappa(sel);
    if (k < cur)
      cur = k;
    else
      sel[p] = old;
  }
  DirectionSet out;
  out.rows = sel;
  out.objective = cur;
  out.components_used = s.cols(sel.size());
  out.condition_number = condition_number(model, sel, out.components_used);
  out.evaluations = s.evaluations;
  out.restart = 0;
  out.restart_objective = {cur};
  return out;
}

DirectionSet brute_force_pair(const Model& model, int stride) {
  if (stride < 1) throw InputError("stride must be >= 1");
  std::vector<std::int32_t> rows;
  for (std::size_t r = 0; r < model.cell_count(); ++r) {
    const merl::Cell c = merl::cell_of(model.cells()[r]);
    if (c.theta_h % stride == 0 && c.theta_d % stride == 0 && c.phi_d % stride == 0)
      rows.push_back(static_cast<std::int32_t>(r));
  }
  const long n = static_cast<long>(rows.size());
  std::vector<double> q0(rows.size()), q1(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    q0[i] = model.q_row(static_cast<std::size_t>(rows[i]))[0];
    q1[i] = model.q_row(static_cast<std::size_t>(rows[i]))[1];
  }
  // kappa^2 = l_max / l_min of A^T A, A = [[a, b], [c, d]]: trace T, det D = (ad - bc)^2,
  // l = T/2 +- sqrt(T^2/4 - D). Minimising kappa = minimising l_max / l_min.
  double best = std::numeric_limits<double>::infinity();
  long bi = 0, bj = 1;
#pragma omp parallel
  {
    double lbest = std::numeric_limits<double>::infinity();
    long li = 0, lj = 1;
#pragma omp for schedule(dynamic, 64)
    for (long i = 0; i < n; ++i)
      for (long j = i + 1; j < n; ++j) {
        const double a = q0[i], b = q1[i], c = q0[j], d = q1[j];
        const double t = a * a + b * b + c * c + d * d, det = (a * d - b * c) * (a * d - b * c);
        const double h = 0.5 * t, disc = std::sqrt(std::max(h * h - det, 0.0));
        const double lmin = h - disc;
        if (!(lmin > 0)) continue;
        const double ratio = (h + disc) / lmin;
        if (ratio < lbest) lbest = ratio, li = i, lj = j;
      }
#pragma omp critical
    if (lbest < best || (lbest == best && (li < bi || (li == bi && lj < bj)))) best = lbest, bi = li, bj = lj;
  }
  DirectionSet out;
  out.rows = {rows[static_cast<std::size_t>(bi)], rows[static_cast<std::size_t>(bj)]};
  out.components_used = 2;
  out.condition_number = condition_number(model, out.rows, 2);
  out.objective = out.condition_number;
  out.evaluations = n * (n - 1) / 2;
  out.restart = 0;
  return out;
}

}  // namespace brdf
