// Timing of the estimation half (docs/benchmarks.md):
//   build/bin/bench_estimation [MODEL]   (default: build/fixtures/merl90.model, made by ctest)
// condition number and replay objective of a 20-point selection, the optimiser at n = 20 with 50
// restarts (both objectives), one reconstruction evaluated at a direction, and the full volume.
#include <chrono>
#include <cstdio>
#include <numbers>

#include "base/rng.h"
#include "brdf/direction_sets.h"
#include "brdf/directions.h"
#include "brdf/reconstruction.h"
#include "brdf/replay_objective.h"

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

template <class F>
double per_call_us(F&& f, int reps) {
  const auto t0 = Clock::now();
  for (int i = 0; i < reps; ++i) f(i);
  return since(t0) / reps * 1e6;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : GANTRY_BUILD_DIR "/fixtures/merl90.model";
  const brdf::Model model = brdf::Model::open(path);
  std::printf("model %s: %zu cells, %d components\n", path.c_str(), model.cell_count(), model.components());
  brdf::Rng rng(1);
  std::vector<std::vector<std::int32_t>> sels(64);
  for (auto& s : sels)
    for (int i = 0; i < 20; ++i) s.push_back(static_cast<std::int32_t>(rng.below(model.cell_count())));
  volatile double sink = 0;
  // Warm-up: touch the rows used (the model is memory-mapped; the first touches are page faults).
  for (const auto& s : sels) sink = sink + brdf::condition_number(model, s, 20);
  std::printf("condition number, 20 x 20:       %.2f us\n",
              per_call_us([&](int i) { sink = sink + brdf::condition_number(model, sels[i % 64], 20); }, 20000));
  std::printf("replay objective, n = 20, k = 20: %.2f us\n",
              per_call_us([&](int i) { sink = sink + brdf::replay_objective(model, sels[i % 64], {20, 40.0}); }, 5000));
  std::printf("replay objective, n = 20, k = 150: %.2f us\n",
              per_call_us([&](int i) { sink = sink + brdf::replay_objective(model, sels[i % 64], {150, 0.01}); }, 2000));

  for (auto obj : {brdf::Objective::condition_number, brdf::Objective::replay}) {
    brdf::OptimizerOptions o;
    o.n = 20;
    o.restarts = 50;
    o.objective = obj;
    const auto t0 = Clock::now();
    const auto s = brdf::optimize_directions(model, o);
    const double secs = since(t0);
    std::printf("optimiser n = 20, 50 restarts, %s: %.1f s (%ld evaluations), objective %.6g, kappa %.4g\n",
                obj == brdf::Objective::replay ? "replay" : "condition number", secs, s.evaluations, s.objective,
                s.condition_number);
    for (long mult : {1L, 5L}) {
      const auto t1 = Clock::now();
      const auto sw = brdf::random_swap_directions(model, o, s.evaluations * mult);
      std::printf("  random-swap baseline, %ldx the evaluations: %.1f s, objective %.6g\n", mult, since(t1), sw.objective);
    }
  }

  std::vector<brdf::RowBlend> rows;
  for (const auto& d : brdf::table1_directions(20)) rows.push_back(*brdf::cell_row(model, brdf::merl::lookup(d)));
  Eigen::MatrixXd y = Eigen::MatrixXd::Random(20, 3);
  // One reconstruction from 20 samples, settings chosen: best (kernel prior, with and without its
  // covariance) against ridge (eq. 12), the choice (held-out folds, cached per model) included.
  {
    brdf::ReconstructionOptions best, ridge;
    ridge.kernel_width = 0;
    const auto sb = brdf::choose_settings(model, rows, best), sr = brdf::choose_settings(model, rows, ridge);
    std::printf("20 samples: choice of settings %.2f ms; reconstruction best (kernel prior) %.2f ms, "
                "without covariance %.2f ms; ridge (eq. 12, k = %d) %.2f ms\n",
                per_call_us([&](int) { sink = sink + brdf::choose_settings(model, rows, best).eta; }, 20) / 1000,
                per_call_us([&](int) { sink = sink + brdf::reconstruct_rows(model, rows, y, nullptr, sb).coefficients()(0, 0); }, 20) / 1000,
                per_call_us([&](int) { sink = sink + brdf::reconstruct_rows(model, rows, y, nullptr, sb, false).coefficients()(0, 0); }, 20) / 1000,
                sr.components,
                per_call_us([&](int) { sink = sink + brdf::reconstruct_rows(model, rows, y, nullptr, sr).coefficients()(0, 0); }, 20) / 1000);
  }
  for (int k : {20, 40, model.components()}) {  // all components: what the kernel prior evaluates
    const auto r = brdf::reconstruct_rows(model, rows, y, nullptr, {k, 1.0});
    std::vector<brdf::HalfDiff> dirs;
    for (int i = 0; i < 1000; ++i) dirs.push_back({rng.uniform(0, 1.2), rng.uniform(0, 1.2), rng.uniform(0, 3.1)});
    std::printf("k = %d: one direction %.3f us", k,
                per_call_us([&](int i) { sink = sink + r.eval(dirs[i % 1000])[0]; }, 200000));
    // Coherent access: a sweep in theta_h at fixed (theta_d, phi_d), as rendering and albedo integrals do.
    std::printf(" (random directions), %.3f us (a coherent sweep)",
                per_call_us([&](int i) { sink = sink + r.eval({(i % 4096) * 1.5 / 4096, 0.6, 1.1})[0]; }, 200000));
    std::vector<float> vol(3 * model.cell_count());
    r.volume(vol.data());
    const double vol_ms = per_call_us([&](int) { r.volume(vol.data()); }, 20) / 1000;
    const double table_ms = per_call_us([&](int) { sink = sink + r.to_merl_table().raw[5]; }, 5) / 1000;
    std::printf(", full volume f_r (3 channels) %.1f ms, as a MERL table %.1f ms\n", vol_ms, table_ms);
  }
  return 0;
}
