// Reconstruction time against the number of samples (docs/benchmarks.md, "Reconstruction from many
// samples"):
//   build/bin/bench_reconstruct [MODEL] [N ...]   (default: build/default.model; 20 200 2000 20000)
// N samples at random model cells of a material outside the model's training set (analytic index 250),
// each with 3 % noise and its sigma, one in 100 made 3x too bright (a bad pixel); reconstruct() with the
// `best` pipeline and its outlier check, as `brdf reconstruct` runs it. Prints the wall time, the
// samples left out and the mapped RMSE over the model's cells against the material.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "base/rng.h"
#include "brdf/analytic/generator.h"
#include "brdf/mapping.h"
#include "brdf/merl_grid.h"
#include "brdf/model_lookup.h"
#include "brdf/reconstruction.h"

namespace {

using Clock = std::chrono::steady_clock;

std::vector<brdf::Sample> samples_of(const brdf::Model& model, const brdf::Material& m, std::size_t n, std::uint64_t seed) {
  brdf::Rng rng(seed);
  std::vector<brdf::Sample> out;
  while (out.size() < n) {
    const std::uint32_t cell = model.cells()[rng.below(model.cell_count())];
    const brdf::HalfDiff hd = brdf::merl::cell_angles(brdf::merl::cell_of(cell));
    brdf::Sample s;
    s.direction = hd;
    const brdf::Rgb truth = m.eval(hd);
    brdf::Rgb sigma{};
    for (int c = 0; c < 3; ++c) {
      sigma[c] = std::max(0.03 * truth[c], 1e-4);
      s.rgb[c] = std::max(0.0, truth[c] + sigma[c] * brdf::standard_normal(rng));
    }
    if (out.size() % 100 == 99)
      for (int c = 0; c < 3; ++c) s.rgb[c] *= 3;
    s.sigma = sigma;
    out.push_back(s);
  }
  return out;
}

// Mapped RMSE (eq. 1 space, the paper's error) against the material over every 37th model cell.
double mapped_rmse(const brdf::Reconstruction& r, const brdf::Material& m) {
  const brdf::Model& model = r.model();
  const double eps = model.mapping().eps;
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t row = 0; row < model.cell_count(); row += 37) {
    const brdf::HalfDiff hd = brdf::merl::cell_angles(brdf::merl::cell_of(model.cells()[row]));
    const auto blend = brdf::blend_rows(model, hd);
    if (!blend) continue;
    const brdf::ModelPoint p = brdf::model_point(model, *blend, 0);
    const brdf::Rgb fit = r.eval(hd), truth = m.eval(hd);
    for (int c = 0; c < 3; ++c) {
      const double d = brdf::map_log_relative(fit[c], p.reference, p.cos_weight, eps) -
                       brdf::map_log_relative(truth[c], p.reference, p.cos_weight, eps);
      sum += d * d;
      ++count;
    }
  }
  return std::sqrt(sum / static_cast<double>(count));
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : GANTRY_BUILD_DIR "/default.model";
  std::vector<std::size_t> counts;
  for (int i = 2; i < argc; ++i) counts.push_back(std::strtoul(argv[i], nullptr, 10));
  if (counts.empty()) counts = {20, 200, 2000, 20000};
  const brdf::Model model = brdf::Model::open(path);
  const auto material = brdf::analytic::generate_materials(251, 7).back();
  std::printf("model %s: %d components; material %s\n", path.c_str(), model.components(), material.name().c_str());
  std::printf("%8s %10s %9s %12s\n", "samples", "wall s", "left out", "mapped RMSE");
  for (const std::size_t n : counts) {
    const auto samples = samples_of(model, material, n, 3);
    brdf::ReconstructionOptions o;
    const auto t0 = Clock::now();
    const brdf::Reconstruction r = brdf::reconstruct(model, samples, o);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("%8zu %10.3f %9zu %12.4f\n", n, s, r.rejected().size(), mapped_rmse(r, material));
  }
  return 0;
}
