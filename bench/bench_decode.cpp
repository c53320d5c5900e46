// Decode time per material onto the MERL grid, and eval() one direction at a time (as the simulator's
// renderer calls it), one core.
//   build/bin/bench_decode [FILE.json|FILE.binary ...]   (default: every ../shared/data/nbrdf/merl material)
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "brdf/analytic/generator.h"
#include "brdf/material_source.h"
#include "brdf/merl_grid.h"

namespace {

const std::vector<std::uint32_t>& all_cells() {
  static const std::vector<std::uint32_t> v = [] {
    std::vector<std::uint32_t> c(brdf::merl::kCells);
    for (std::uint32_t l = 0; l < c.size(); ++l) c[l] = l;
    return c;
  }();
  return v;
}

double time_decode(const brdf::Material& m, std::vector<float>& out, const std::vector<std::uint32_t>& cells) {
  const auto t0 = std::chrono::steady_clock::now();
  m.decode(cells, out.data());
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Seconds per eval() call over the cells in `cells`, one direction each.
double time_eval(const brdf::Material& m, const std::vector<std::uint32_t>& cells) {
  double sink = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto l : cells) sink += m.eval(brdf::merl::cell_angles(brdf::merl::cell_of(l)))[1];
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!(sink == sink)) std::printf("(NaN in eval)\n");
  return s / static_cast<double>(cells.size());
}

void report(const char* what, std::vector<double> t) {
  std::sort(t.begin(), t.end());
  std::printf("%-28s n=%3zu  median %.3f s  min %.3f s  max %.3f s\n", what, t.size(), t[t.size() / 2], t.front(),
              t.back());
}

}  // namespace

int main(int argc, char** argv) {
  omp_set_num_threads(1);
  std::vector<std::filesystem::path> paths;
  for (int i = 1; i < argc; ++i) paths.emplace_back(argv[i]);
  if (paths.empty()) paths.emplace_back(GANTRY_SHARED_DATA_DIR "/nbrdf/merl");
  const auto materials = brdf::open_materials(paths);
  std::vector<float> out(3 * brdf::merl::kCells);
  const auto& valid = brdf::merl::horizon_valid_cells();
  time_decode(*materials.front(), out, valid);  // first call builds the shared input table
  const auto builtin = brdf::analytic::generate_materials(21, 1);
  for (const auto* cells : {&valid, &all_cells()}) {
    std::printf("-- %zu cells per material (%s)\n", cells->size(), cells == &valid ? "horizon-valid, as training decodes" : "the full grid");
    std::vector<double> t;
    for (const auto& m : materials) t.push_back(time_decode(*m, out, *cells));
    report("measured (files given)", t);
    t.clear();
    for (const auto& m : builtin) t.push_back(time_decode(m, out, *cells));
    report("built-in analytic", t);
  }
  // Every 97th horizon-valid cell: 11,459 directions spread over the domain.
  std::vector<std::uint32_t> some;
  for (std::size_t i = 0; i < valid.size(); i += 97) some.push_back(valid[i]);
  std::printf("-- eval(), one direction a call, %zu directions per material\n", some.size());
  std::vector<double> t;
  for (const auto& m : materials) t.push_back(1e6 * time_eval(*m, some));
  std::sort(t.begin(), t.end());
  std::printf("%-28s n=%3zu  median %.3f us  min %.3f us  max %.3f us\n", "measured (files given)", t.size(),
              t[t.size() / 2], t.front(), t.back());
}
