#include "brdf/analytic/two_lobe.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <utility>

namespace brdf::analytic {
namespace {

double logistic(double x) { return 1.0 / (1.0 + std::exp(-x)); }
double colour(double z) { return std::exp(std::clamp(z, kLnColourMin, kLnColourMax)); }

}  // namespace

static_assert(kTwoLobeParams == 18, "this file (and tools/fit_priors, core/src/analytic/generator.cpp) index the 18-parameter layout by hand");

ParamRange two_lobe_param_range(int k) {
  if (k < 0 || k >= kTwoLobeParams) std::abort();
  const ParamRange colour_range{kLnColourMin, kLnColourMax};
  if (k < 3) return colour_range;
  if (k < 15) {  // lobe j's block from b = 3 + 6 j: colour b..b+2, gain b+3, alpha and gamma logits
    const int offset = (k - 3) % 6;
    if (offset < 3) return colour_range;
    if (offset == 3) return {std::log(kGainMin), std::log(kGainMax)};
  }
  return {-kLogitBound, kLogitBound};
}

TwoLobe two_lobe_from_params(const TwoLobeParams& z) {
  TwoLobe t;
  for (int c = 0; c < 3; ++c) t.diffuse[c] = colour(z[c]);
  t.edge = logistic(z[15]);
  for (int j = 0; j < 2; ++j) {
    const int b = 3 + 6 * j;
    const double f0 = 1.0 / std::clamp(std::exp(z[b + 3]), kGainMin, kGainMax);
    GtrLobe& l = t.lobe[j];
    l.fresnel = SchlickFresnel{{f0, f0, f0}};
    for (int c = 0; c < 3; ++c) l.tint[c] = colour(z[b + c]) / f0;
    l.cos_power = logistic(z[16 + j]);
    l.alpha = kAlphaMin + (kAlphaMax - kAlphaMin) * logistic(z[b + 4]);
    l.gamma = 1.0 + kGammaMinusOneMin + (kGammaMinusOneMax - kGammaMinusOneMin) * logistic(z[b + 5]);
  }
  return t;
}

TwoLobeParams sharper_lobe_first(const TwoLobeParams& z) {
  TwoLobeParams out = z;
  if (z[13] >= z[7]) return out;  // alpha is increasing in its logit
  for (int k = 0; k < 6; ++k) std::swap(out[3 + k], out[9 + k]);
  std::swap(out[16], out[17]);
  return out;
}

Rgb eval_two_lobe(const TwoLobe& t, const Eigen::Vector3d& wi, const Eigen::Vector3d& wo) {
  const Rgb d = eval_lobe(EdgeDarkDiffuse{t.diffuse, t.edge}, wi, wo);
  const Rgb l0 = eval_lobe(t.lobe[0], wi, wo), l1 = eval_lobe(t.lobe[1], wi, wo);
  return {d[0] + l0[0] + l1[0], d[1] + l0[1] + l1[1], d[2] + l0[2] + l1[2]};
}

AnalyticMaterial two_lobe_material(std::string name, const TwoLobeParams& z) {
  const TwoLobe t = two_lobe_from_params(z);
  return AnalyticMaterial(std::move(name), {EdgeDarkDiffuse{t.diffuse, t.edge}, t.lobe[0], t.lobe[1]});
}

}  // namespace brdf::analytic
