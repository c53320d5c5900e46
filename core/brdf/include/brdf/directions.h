#pragma once
// Optimal sampling directions (Nielsen et al. 2015, Sec. 4): choose n cells whose rows of Q, restricted to
// the first min(n, k) columns, have the smallest condition number kappa = s_max / s_min (eq. 9-11).
#include <cstdint>
#include <span>
#include <vector>

#include "brdf/merl_grid.h"
#include "brdf/model_file.h"
#include <functional>

#include "brdf/reconstruction.h"

namespace brdf {

// kappa of the rows (model row indices) of Q, first `cols` columns (cols <= rows.size()). For one row,
// the paper's leverage: returns 1 / |row| so that the largest row norm is the best (the smaller-is-better
// convention of kappa). Infinity when the selection is rank-deficient.
double condition_number(const Model& model, std::span<const std::int32_t> rows, int cols);

enum class Objective {
  condition_number,  // the paper's kappa of the first min(n, k) columns
  replay,            // expected reconstruction error over the training observations (replay_objective.h)
};

struct OptimizerOptions {
  int n = 20;
  Objective objective = Objective::condition_number;
  // For Objective::replay: the reconstruction being designed for. components <= 0 means "as the
  // paper": k = number of points so far, eta as given.
  RidgeSettings ridge{0, 40.0};
  int restarts = 50;
  int candidates = 500;                     // random candidates per added point
  std::uint64_t seed = 1;
  const std::vector<std::uint8_t>* mask = nullptr;  // 1,458,000 bytes, 1 = reachable; null = all model cells
  double min_relative_gain = 1e-5;          // 0.001 % (reference code), three times in a row to stop
  // Asked before each restart (from any thread); true ends the optimisation with brdf::Cancelled.
  std::function<bool()> cancelled;
  // Told after each restart ends: restarts ended so far of `restarts` (from the thread that ran it;
  // calls may overlap, each with a larger count).
  std::function<void(int ended, int restarts)> on_restart;
};

struct DirectionSet {
  std::vector<std::int32_t> rows;  // model rows, in the order chosen
  double condition_number = 0;    // kappa of the final set (first min(n, k) columns), whatever the objective
  double objective = 0;           // the objective's value (kappa, or the replay MSE)
  int components_used = 0;
  int restart = -1;                // which restart produced it
  std::vector<double> restart_objective;  // the final objective of every restart
  long evaluations = 0;            // objective evaluations, summed over restarts
};

// The paper's optimiser: leverage point first, then greedy addition from random candidates, then
// one-at-a-time moves along +-theta_h, +-theta_d, +-phi_d (3 cells, then 1), never merging points;
// random restarts keep the best. Deterministic for a seed, whatever the thread count (restart r uses
// its own generator seeded from (seed, r); ties go to the lower restart).
DirectionSet optimize_directions(const Model& model, const OptimizerOptions& o);

// Baseline after Matusik et al. 2003: start from n random allowed cells; repeatedly propose swapping a
// random selected point for a random allowed cell and keep the swap if the objective drops; stop after
// `evaluations` objective evaluations (a budget, so runs are deterministic and comparable with
// optimize_directions().evaluations).
DirectionSet random_swap_directions(const Model& model, const OptimizerOptions& o, long evaluations);

// Brute-force global minimum of kappa for n = 2 over a coarsened grid: the model cells whose
// (theta_h, theta_d, phi_d) bins are all multiples of `stride`. kappa of a 2 x 2 selection in closed form.
DirectionSet brute_force_pair(const Model& model, int stride);

// The allowed model rows under a mask (all rows if mask is null). Throws InputError for a mask of the
// wrong size or one that allows fewer than n cells.
std::vector<std::int32_t> allowed_rows(const Model& model, const std::vector<std::uint8_t>* mask, int n);

}  // namespace brdf
