#include <algorithm>
#include <cstdio>
#include <memory>
#include <numbers>

#include "base/error.h"
#include "base/output_file.h"
#include "brdf/merl_binary.h"
#include "commands.h"
#include "brdf/dirs_file.h"
#include "model_paths.h"
#include "pipeline_args.h"
#include "base/units.h"
#include <optional>

namespace brdf::cli {
namespace {

struct ReconstructArgs {
  std::string model, samples, out, reconstruction = "best", json;
  int components = 0;
  double eta = 0;
  bool soft_specular = false, keep_outliers = false;
};

int run_reconstruct(const ReconstructArgs& a) {
  const Model model = Model::open(a.model);
  const auto samples = read_samples(a.samples);
  ReconstructionOptions o = reconstruction_options(a.reconstruction, a.components, a.eta);
  o.reject_outliers = !a.keep_outliers;
  check_output_target(a.out, "MERL .binary");
  if (!a.json.empty()) check_output_target(a.json, "summary");
  std::optional<Model> soft, specular;
  std::string role = model.info().role;
  double ratio = 0;
  std::optional<Reconstruction> chosen;
  if (a.soft_specular) {
    soft.emplace(Model::open(sibling_model(a.model, "soft")));
    specular.emplace(Model::open(sibling_model(a.model, "specular")));
    auto split = reconstruct_soft_specular(model, *soft, *specular, samples, o);
    role = split.role;
    ratio = split.peak_ratio;
    chosen.emplace(std::move(split.reconstruction));
  } else {
    chosen.emplace(reconstruct(model, samples, o));
  }
  const Reconstruction& r = *chosen;
  write_merl_binary(a.out, r.to_merl_table());

  constexpr double deg = kRadPerDeg;
  nlohmann::json summary{{"model_checksum", model.checksum_hex()},
                         {"reconstruction", a.reconstruction},
                         {"components", r.settings().components},
                         {"eta", r.settings().eta},
                         {"kernel_width", r.settings().kernel_width},
                         {"samples", samples.size()},
                         {"model_role", role},
                         {"used_model_checksum", r.model().checksum_hex()},
                         {"out", a.out}};
  std::printf("reconstructed %s from %zu samples (%s: k = %d, eta = %g%s), model %s\n", a.out.c_str(), samples.size(),
              a.reconstruction.c_str(), r.settings().components, r.settings().eta,
              r.settings().kernel_width > 0 ? ", kernel prior" : "", model.checksum_hex().c_str());
  if (a.soft_specular)
    std::printf("  Sec. 8: peak ratio %.4g on the joint reconstruction -> %s model\n", ratio, role.c_str());
  std::printf("  sample  residual (mapped, r g b)      sigma of the fit (mapped)   outlier score\n");
  nlohmann::json per_sample = nlohmann::json::array(), rejected = nlohmann::json::array();
  Eigen::Index kept = 0;  // residuals() holds the samples the reconstruction kept
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double score = i < r.outlier_scores().size() ? r.outlier_scores()[i] : 0.0;
    const bool out = std::any_of(r.rejected().begin(), r.rejected().end(),
                                 [&](const OutlierScore& x) { return x.index == static_cast<int>(i); });
    if (out) {
      std::printf("  %6zu  left out: disagrees with the other samples (robust |z| %.1f > %g)\n", i, score,
                  o.outliers.threshold);
      per_sample.push_back({{"rejected", true}, {"outlier_score", score}});
      rejected.push_back(i);
      continue;
    }
    const Rgb s = r.mapped_sigma(samples[i].direction);
    const auto res = r.residuals().row(kept++);
    std::printf("  %6zu  %8.4f %8.4f %8.4f    %8.4f %8.4f %8.4f    %8.2f\n", i, res(0), res(1), res(2), s[0], s[1], s[2],
                score);
    per_sample.push_back({{"residual_mapped", {res(0), res(1), res(2)}}, {"sigma_mapped", {s[0], s[1], s[2]}},
                          {"outlier_score", score}});
  }
  summary["per_sample"] = per_sample;
  summary["rejected_samples"] = rejected;
  nlohmann::json albedo = nlohmann::json::array();
  bool flagged = false;
  std::printf("  albedo at incidence (r g b):\n");
  for (int t = 0; t <= 80; t += 10) {
    const Rgb al = r.albedo(t * deg);
    const bool high = al[0] > 1 || al[1] > 1 || al[2] > 1;
    flagged |= high;
    std::printf("    %2d deg  %.4f %.4f %.4f%s\n", t, al[0], al[1], al[2], high ? "  ABOVE 1: not physically plausible" : "");
    albedo.push_back({{"theta_i_deg", t}, {"rgb", {al[0], al[1], al[2]}}, {"above_one", high}});
  }
  summary["albedo"] = albedo;
  summary["albedo_above_one"] = flagged;
  if (!a.json.empty()) write_json(a.json, summary);
  return 0;
}

}  // namespace

Action add_reconstruct(CLI::App& app) {
  auto a = std::make_shared<ReconstructArgs>();
  app.add_option("--model", a->model, "The model file")->required();
  app.add_option("--samples", a->samples, "SAMPLES.json")->required();
  app.add_option("--out", a->out, "The MERL .binary to write")->required();
  app.add_option("--reconstruction", a->reconstruction, "paper, best or ridge")->capture_default_str();
  app.add_option("--components", a->components, "Override k")->check(CLI::Range(1, 100000));
  app.add_option("--eta", a->eta, "Override eta")->check(finite_positive());
  app.add_option("--json", a->json, "Write a summary: settings, residuals, uncertainty, albedo, samples left out");
  app.add_flag("--keep-outliers", a->keep_outliers,
               "Use every sample, also those that disagree with the others beyond their uncertainty");
  app.add_flag("--soft-specular", a->soft_specular,
               "Sec. 8: choose between MODEL's .soft and .specular siblings (from train --split soft-specular)");
  return [a] { return run_reconstruct(*a); };
}

}  // namespace brdf::cli
