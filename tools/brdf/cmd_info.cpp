#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>

#include "brdf/evaluation.h"
#include "brdf/grid_material.h"
#include "brdf/image_difference.h"
#include "brdf/material_source.h"
#include "brdf/model_file.h"
#include "commands.h"
#include "test_materials.h"
#include "base/units.h"

namespace brdf::cli {
namespace {

struct InfoArgs {
  std::string model;
  std::vector<std::string> test;
  int image_size = 0;
};

// Projection RMSE (mapped, mean over channels) of a prepared material onto the first k components:
// ||x - mu||^2 - sum_{i<k} (g_i / sigma_i)^2 (evaluation.h's identity).
double projection_at(const Model& m, const TestMaterial& t, int k) {
  double sum = 0;
  for (int c = 0; c < 3; ++c) {
    double e2 = t.norm2(c);
    for (int i = 0; i < k; ++i) e2 -= std::pow(t.g(i, c) / m.sigma()[static_cast<std::size_t>(i)], 2);
    sum += std::sqrt(std::max(e2, 0.0) / static_cast<double>(m.cell_count()));
  }
  return sum / 3.0;
}

// How well the model spans materials outside its training: projection errors at k = 0, 1, 5, 10, 20, all,
// and with image_size > 0 two rendered-image errors against the material: of the material on the grid
// (grid_material.h: what the MERL grid alone loses) and of its projection onto all components (the floor
// of any reconstruction's rendering with this model: its span and the grid).
void print_test_projection(const Model& m, const std::vector<std::string>& test, int image_size) {
  const auto owned = open_test_materials(test);
  std::vector<const Material*> mats;
  for (const auto& x : owned) mats.push_back(x.get());
  const auto tests = prepare_test_materials(m, mats);
  std::vector<int> ks;
  for (int k : {0, 1, 5, 10, 20, m.components()})
    if (k <= m.components() && std::find(ks.begin(), ks.end(), k) == ks.end()) ks.push_back(k);
  std::printf("test         %zu materials, projection RMSE (mapped) at k =", tests.size());
  for (int k : ks) std::printf(" %d", k);
  if (image_size > 0)
    std::printf("; %d px images, mean/max/>4, of the material on the grid and of its projection onto all %d", image_size,
                m.components());
  std::printf(":\n");
  std::vector<double> mean(ks.size(), 0.0);
  const RenderOptions ro{image_size, RenderOptions{}.exposure};
  for (std::size_t ti = 0; ti < tests.size(); ++ti) {
    const TestMaterial& t = tests[ti];
    std::printf("  %-32s", t.name.c_str());
    for (std::size_t i = 0; i < ks.size(); ++i) {
      const double e = projection_at(m, t, ks[i]);
      mean[i] += e / static_cast<double>(tests.size());
      std::printf(" %.4f", e);
    }
    if (image_size > 0) {
      const Image reference = render_sphere(*mats[ti], ro);
      const Reconstruction r = projection_reconstruction(m, t);
      for (const ImageDifference& d : {image_difference(render_sphere(GridBlendedMaterial(m, *mats[ti]), ro), reference),
                                       image_difference(render_sphere(ReconstructedMaterial(t.name, r), ro), reference)})
        std::printf("  %.2f/%d/%.4f", d.mean_levels, d.max_levels, d.fraction_over_4);
    }
    std::printf("\n");
  }
  std::printf("  %-32s", "mean");
  for (double e : mean) std::printf(" %.4f", e);
  std::printf("\n");
}

int run_info(const InfoArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const Model m = Model::open(a.model);
  const double load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const ModelInfo& info = m.info();
  std::printf("model        %s\n", a.model.c_str());
  std::printf("format       gantry PCA model v%u, %zu bytes, hash %s (payload verified, %.1f ms)\n", kModelFormatVersion,
              m.file_bytes(), m.checksum_hex().c_str(), load_ms);
  std::printf("grid         90 x 90 x 180 (theta_h, theta_d, phi_d), %zu cells in the model\n", m.cell_count());
  std::printf("mapping      log-relative, eps %.6g, cosine clip %.6g, reference = per-cell median\n", m.mapping().eps,
              m.mapping().cos_clip);
  std::printf("role         %s\n", info.role.c_str());
  std::printf("source       %s\n", info.source.c_str());
  std::printf("training     %zu materials, %d observations:\n", info.materials.size(), m.observations());
  const auto& rule = info.split_rule;
  for (std::size_t t = 0; t < info.materials.size(); ++t)
    std::printf("  %-32s peak ratio %10.3g  %s\n", info.materials[t].c_str(), info.peak_ratio[t],
                rule.is_specular(info.peak_ratio[t]) ? "specular" : "soft");
  std::printf("split rule   specular if f(%g,%g,%g deg) / f(%g,%g,%g deg) > %g (Sec. 8)\n",
              rad_to_deg(rule.in_peak.theta_h_rad), rad_to_deg(rule.in_peak.theta_d_rad),
              rad_to_deg(rule.in_peak.phi_d_rad), rad_to_deg(rule.out_of_peak.theta_h_rad),
              rad_to_deg(rule.out_of_peak.theta_d_rad), rad_to_deg(rule.out_of_peak.phi_d_rad), rule.threshold);
  std::printf("components   %d\n", m.components());
  std::printf("  %4s %14s %10s %10s", "k", "sigma", "explained", "cumulative");
  if (!info.holdout.empty()) std::printf(" %16s", "held-out RMSE");
  std::printf("\n");
  double cum = 0;
  auto holdout_rmse = [&](int k) {
    double s = 0;
    for (const auto& h : info.holdout) s += h.rmse_by_k[k][0] + h.rmse_by_k[k][1] + h.rmse_by_k[k][2];
    return s / (3.0 * info.holdout.size());
  };
  if (!info.holdout.empty()) std::printf("  %4d %14s %10s %10s %16.4f\n", 0, "(mean only)", "", "", holdout_rmse(0));
  for (int k = 0; k < m.components(); ++k) {
    cum += info.explained_variance[k];
    std::printf("  %4d %14.4f %10.6f %10.6f", k + 1, m.sigma()[k], info.explained_variance[k], cum);
    if (!info.holdout.empty()) std::printf(" %16.4f", holdout_rmse(k + 1));
    std::printf("\n");
  }
  if (!info.holdout.empty()) {
    std::printf("held out     %zu materials, projection RMSE (mapped) per material at k = 1, 5, 10, 20, all:\n",
                info.holdout.size());
    for (const auto& h : info.holdout) {
      std::printf("  %-32s", h.material.c_str());
      for (int k : {1, 5, 10, 20, m.components()}) {
        if (k > m.components()) continue;
        const auto& e = h.rmse_by_k[k];
        std::printf(" %.4f", (e[0] + e[1] + e[2]) / 3.0);
      }
      std::printf("\n");
    }
  }
  if (!a.test.empty()) print_test_projection(m, a.test, a.image_size);
  return 0;
}

}  // namespace

Action add_info(CLI::App& app) {
  auto a = std::make_shared<InfoArgs>();
  app.add_option("MODEL", a->model, "The model file")->required();
  CLI::Option* test = app.add_option("--test", a->test,
                 "Materials (MERL .binary, nbrdf-mlp-1 .json, folders, or sample:NAME) to project onto the model: how well it spans them");
  app.add_option("--image-size", a->image_size,
                 "With --test: sphere size [px] of two rendered-image errors against each material (paper Fig. 2 "
                 "lights, 8-bit sRGB): the material on the MERL grid, and its projection onto all components (the "
                 "floor of any reconstruction's rendering); 0 skips them")
      ->capture_default_str()
      ->check(CLI::Range(0, 2048))
      ->needs(test);
  return [a] { return run_info(*a); };
}

}  // namespace brdf::cli
