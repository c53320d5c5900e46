#include "brdf/analytic/material.h"

#include <cstdio>

#include "brdf/analytic/fresnel.h"
#include "brdf/merl_grid.h"

namespace brdf::analytic {

AnalyticMaterial::AnalyticMaterial(std::string name, std::vector<Lobe> base, std::optional<Coating> coating)
    : name_(std::move(name)), base_(std::move(base)), coating_(coating) {
  for (Lobe& l : base_)
    if (auto* g = std::get_if<GtrLobe>(&l)) g->ln_norm = gtr_ln_norm(g->alpha, g->gamma);
}

void AnalyticMaterial::decode(std::span<const std::uint32_t> cells, float* out) const {
  const auto& views = merl::cell_light_views();
  const long n = static_cast<long>(cells.size());
#pragma omp parallel for schedule(static)
  for (long q = 0; q < n; ++q) {
    const LightView& lv = views[cells[static_cast<std::size_t>(q)]];
    const Rgb v = eval_vectors(lv.light, lv.view);
    for (int c = 0; c < 3; ++c) out[c * n + q] = static_cast<float>(v[c]);
  }
}

Rgb AnalyticMaterial::eval_vectors(const Eigen::Vector3d& wi, const Eigen::Vector3d& wo) const {
  if (wi.z() <= 0.0 || wo.z() <= 0.0) return {0, 0, 0};
  Rgb base{0, 0, 0};
  LobeEvaluator lobes(wi, wo);
  for (const Lobe& l : base_) {
    const Rgb v = lobes(l);
    for (int c = 0; c < 3; ++c) base[c] += v[c];
  }
  if (!coating_) return base;
  const double t = (1.0 - fresnel_dielectric(wi.z(), coating_->eta)) * (1.0 - fresnel_dielectric(wo.z(), coating_->eta));
  const Rgb coat = eval_lobe(MicrofacetLobe{coating_->distribution, coating_->alpha, DielectricFresnel{coating_->eta}, {1, 1, 1}}, wi, wo);
  return {coat[0] + t * base[0], coat[1] + t * base[1], coat[2] + t * base[2]};
}

Rgb AnalyticMaterial::eval(const HalfDiff& hd) const {
  const LightView lv = to_light_view(hd);
  return eval_vectors(lv.light, lv.view);
}

namespace {
struct Describe {
  std::string operator()(const Lambertian&) const { return "lambert"; }
  std::string operator()(const OrenNayar&) const { return "oren-nayar"; }
  std::string operator()(const EdgeDarkDiffuse& l) const {
    char b[48];
    std::snprintf(b, sizeof b, "diffuse(edge=%.2f)", l.edge);
    return b;
  }
  std::string operator()(const MicrofacetLobe& l) const {
    char b[64];
    std::snprintf(b, sizeof b, "%s(a=%.3f,%s)", l.distribution == Distribution::ggx ? "ggx" : "beckmann", l.alpha,
                  l.fresnel.index() == 0 ? "schlick" : l.fresnel.index() == 1 ? "dielectric" : "conductor");
    return b;
  }
  std::string operator()(const GtrLobe& l) const {
    char b[64];
    std::snprintf(b, sizeof b, "gtr(a=%.3f,g=%.2f%s)", l.alpha, l.gamma, l.shape ? ",shaped" : "");
    return b;
  }
  std::string operator()(const Retroreflective&) const { return "retro"; }
  std::string operator()(const Sheen&) const { return "sheen"; }
};
}  // namespace

std::string AnalyticMaterial::describe() const {
  std::string s;
  for (const Lobe& l : base_) s += (s.empty() ? "" : " + ") + std::visit(Describe{}, l);
  if (coating_) {
    char b[64];
    std::snprintf(b, sizeof b, " under coat(eta=%.2f,a=%.3f)", coating_->eta, coating_->alpha);
    s += b;
  }
  return s;
}

}  // namespace brdf::analytic
