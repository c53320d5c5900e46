// fit-priors: development-time fit of measured materials to the built-in database's two-lobe family
// and of per-family Gaussian priors to the fitted parameters (docs/model.md). Not part of the product:
// its output, core/brdf/generated/fitted_priors.cpp, holds only the families' means and covariances.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "base/output_file.h"
#include "brdf/material_source.h"
#include "cli/run_tool.h"
#include "family_priors.h"
#include "two_lobe_fit.h"

namespace {

namespace zi = brdf::analytic::two_lobe_z;

struct Args {
  std::vector<std::string> materials;
  std::string out, fits;
  int families = 4;
  int kmeans_restarts = 1;
  int partitions = 1;
  int cells = 3000;
  int check_cells = 40000;
  std::uint64_t seed = 1;
  double shrink = 0.2;
  double eps = 1e-3;
  double cos_clip = 0.01;
};

int run(const Args& a) {
  std::vector<std::filesystem::path> paths(a.materials.begin(), a.materials.end());
  const auto mats = brdf::open_materials(paths);
  brdf::check_output_target(a.out, "priors source");
  if (!a.fits.empty()) brdf::check_output_target(a.fits, "fits file");
  const fit_priors::FitCells cells = fit_priors::sample_cells(a.cells, a.seed, a.cos_clip);
  const fit_priors::FitCells check = fit_priors::sample_cells(a.check_cells, a.seed + 1, a.cos_clip);
  const int n = static_cast<int>(mats.size());
  if (a.families > n)
    throw brdf::InputError("--families " + std::to_string(a.families) + " exceeds the " + std::to_string(n) +
                           " materials given");
  std::vector<fit_priors::FitResult> fits(static_cast<std::size_t>(n));
  std::vector<double> check_rmse(static_cast<std::size_t>(n));
  for (const auto& m : mats) m->prepare();
#pragma omp parallel for schedule(dynamic, 1)
  for (int i = 0; i < n; ++i) {
    fits[static_cast<std::size_t>(i)] = fit_priors::fit_two_lobe(*mats[static_cast<std::size_t>(i)], cells, a.eps);
    check_rmse[static_cast<std::size_t>(i)] =
        fit_priors::mapped_rmse(*mats[static_cast<std::size_t>(i)], fits[static_cast<std::size_t>(i)].z, check, a.eps);
  }
  nlohmann::json j = nlohmann::json::array();
  std::vector<brdf::analytic::TwoLobeParams> z;
  double mean_fit = 0, mean_check = 0;
  for (int i = 0; i < n; ++i) {
    const auto& f = fits[static_cast<std::size_t>(i)];
    const auto t = brdf::analytic::two_lobe_from_params(f.z);
    std::printf("%-28s fit %.4f check %.4f  rho_d %.3f  alpha %.4f/%.3f  gamma %.2f/%.2f  gain %.2f/%.2f\n",
                mats[static_cast<std::size_t>(i)]->name().c_str(), f.rmse, check_rmse[static_cast<std::size_t>(i)],
                t.diffuse[1], t.lobe[0].alpha, t.lobe[1].alpha, t.lobe[0].gamma, t.lobe[1].gamma, std::exp(f.z[zi::lobe_gain(0)]), std::exp(f.z[zi::lobe_gain(1)]));
    mean_fit += f.rmse / n;
    mean_check += check_rmse[static_cast<std::size_t>(i)] / n;
    z.push_back(f.z);
    j.push_back({{"name", mats[static_cast<std::size_t>(i)]->name()}, {"z", f.z}, {"fit_rmse", f.rmse},
                 {"check_rmse", check_rmse[static_cast<std::size_t>(i)]}});
  }
  std::printf("mean mapped RMSE of the fits: %.4f (fit cells), %.4f (check cells)\n", mean_fit, mean_check);
  std::vector<double> inertia;
  const auto families =
      fit_priors::partition_mixture(z, a.families, a.seed, a.shrink, a.kmeans_restarts, a.partitions, inertia);
  for (std::size_t p = 0; p < inertia.size(); ++p)
    std::printf("k-means partition %zu (seed %llu): inertia %.6g (standardised)\n", p + 1,
                static_cast<unsigned long long>(a.seed + p), inertia[p]);
  for (const auto& f : families) std::printf("family %-22s %zu materials\n", f.name.c_str(), f.members.size());
  std::string restarts_note;
  if (a.kmeans_restarts > 1)
    restarts_note.append(" (least inertia of ").append(std::to_string(a.kmeans_restarts)).append(" seedings)");
  if (a.partitions > 1)
    restarts_note.append(" in each of ").append(std::to_string(a.partitions)).append(" partitions (seeds from ")
        .append(std::to_string(a.seed)).append("), mixed");
  char prov[512];
  std::snprintf(prov, sizeof prov,
                "// From %d NBRDF fits of the MERL materials (Matusik et al. 2003; Sztrajman et al. 2021), fitted on\n"
                "// %zu cells (seed %llu, eps %g, cos clip %g): mean mapped RMSE %.4f on %zu check cells;\n"
                "// %d families by k-means%s, covariance shrink %g.\n",
                n, cells.cw.size(), static_cast<unsigned long long>(a.seed), a.eps, a.cos_clip, mean_check,
                check.cw.size(), a.families, restarts_note.c_str(), a.shrink);
  brdf::write_output_file(a.out, fit_priors::priors_source(families, prov), "priors source");
  if (!a.fits.empty()) brdf::write_output_file(a.fits, j.dump(1) + "\n", "fits file");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{"fit-priors - fit measured materials to the two-lobe family and its family priors"};
  app.add_option("--materials", a.materials, "NBRDF .json or MERL .binary files, or folders of them")->required();
  app.add_option("--out", a.out, "The C++ table to write (core/brdf/generated/fitted_priors.cpp)")->required();
  app.add_option("--fits", a.fits, "Also write each material's fitted parameters (JSON)");
  app.add_option("--families", a.families, "Number of families")->capture_default_str()->check(CLI::Range(1, 20));
  app.add_option("--kmeans-restarts", a.kmeans_restarts, "k-means++ seedings; the least inertia is kept")
      ->capture_default_str()->check(CLI::Range(1, 10000));
  app.add_option("--partitions", a.partitions, "k-means partitions (seeds seed, seed + 1, ...) whose families are mixed")
      ->capture_default_str()->check(CLI::Range(1, 100));
  app.add_option("--cells", a.cells, "Cells per fit")->capture_default_str()->check(CLI::Range(100, 200000));
  app.add_option("--seed", a.seed, "Seed of the cells and the clustering")->capture_default_str();
  app.add_option("--shrink", a.shrink, "Covariance shrink towards the diagonal")->capture_default_str()
      ->check(cli::finite_in(0, 1));
  if (auto code = cli::parse_command_line(app, argc, argv)) return *code;
  try {
    return run(a);
  } catch (const brdf::InputError& e) {
    std::fprintf(stderr, "fit-priors: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fit-priors: %s\n", e.what());
    return 1;
  }
}
