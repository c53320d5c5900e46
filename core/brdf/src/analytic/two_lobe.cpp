#include "brdf/analytic/two_lobe.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <utility>

namespace brdf::analytic {
namespace {

namespace zi = two_lobe_z;

double logistic(double x) { return 1.0 / (1.0 + std::exp(-x)); }
double colour(double z) { return std::exp(std::clamp(z, kLnColourMin, kLnColourMax)); }

// Every index of the layout is used exactly once, so that no parameter is forgotten or shared.
constexpr bool layout_is_a_bijection() {
  std::array<int, kTwoLobeParams> uses{};
  bool in_range = true;
  auto use = [&](int k) {
    if (k < 0 || k >= kTwoLobeParams) in_range = false;
    else ++uses[static_cast<std::size_t>(k)];
  };
  use(zi::edge());
  for (int c = 0; c < 3; ++c) use(zi::diffuse(c));
  for (int j = 0; j < 2; ++j) {
    for (int c = 0; c < 3; ++c) use(zi::lobe_colour(j, c));
    for (int k : {zi::lobe_gain(j), zi::lobe_alpha(j), zi::lobe_gamma(j), zi::cos_power(j)}) use(k);
  }
  for (int k = 0; k < kShapeHalfKnots; ++k) use(zi::shape_half(k));
  for (int k = 0; k < kShapeDiffKnots; ++k) use(zi::shape_diff(k));
  for (int j = 0; j < 2; ++j) use(zi::width_grazing(j));
  for (int u : uses)
    if (u != 1) return false;
  return in_range;
}
static_assert(layout_is_a_bijection(), "two_lobe_z must give each of the kTwoLobeParams parameters one index");

}  // namespace

ParamRange two_lobe_param_range(int k) {
  if (k < 0 || k >= kTwoLobeParams) std::abort();
  const ParamRange colour_range{kLnColourMin, kLnColourMax};
  for (int c = 0; c < 3; ++c)
    if (k == zi::diffuse(c) || k == zi::lobe_colour(0, c) || k == zi::lobe_colour(1, c)) return colour_range;
  if (k == zi::lobe_gain(0) || k == zi::lobe_gain(1)) return {std::log(kGainMin), std::log(kGainMax)};
  if (k == zi::width_grazing(0) || k == zi::width_grazing(1)) return {-kWidthLnBound, kWidthLnBound};
  if (k >= zi::shape_half(0)) return {-kShapeLnBound, kShapeLnBound};
  return {-kLogitBound, kLogitBound};
}

TwoLobe two_lobe_from_params(const TwoLobeParams& z) {
  TwoLobe t;
  for (int c = 0; c < 3; ++c) t.diffuse[c] = colour(z[zi::diffuse(c)]);
  t.edge = logistic(z[zi::edge()]);
  LobeShape shape;
  for (int k = 0; k < kShapeHalfKnots; ++k)
    shape.ln_half[static_cast<std::size_t>(k)] = std::clamp(z[zi::shape_half(k)], -kShapeLnBound, kShapeLnBound);
  for (int k = 0; k < kShapeDiffKnots; ++k)
    shape.ln_diff[static_cast<std::size_t>(k)] = std::clamp(z[zi::shape_diff(k)], -kShapeLnBound, kShapeLnBound);
  for (int j = 0; j < 2; ++j) {
    const double f0 = 1.0 / std::clamp(std::exp(z[zi::lobe_gain(j)]), kGainMin, kGainMax);
    GtrLobe& l = t.lobe[j];
    l.fresnel = SchlickFresnel{{f0, f0, f0}};
    for (int c = 0; c < 3; ++c) l.tint[c] = colour(z[zi::lobe_colour(j, c)]) / f0;
    l.cos_power = logistic(z[zi::cos_power(j)]);
    l.shape = shape;
    l.shape->ln_width_grazing = std::clamp(z[zi::width_grazing(j)], -kWidthLnBound, kWidthLnBound);
    l.alpha = kAlphaMin + (kAlphaMax - kAlphaMin) * logistic(z[zi::lobe_alpha(j)]);
    l.gamma = 1.0 + kGammaMinusOneMin + (kGammaMinusOneMax - kGammaMinusOneMin) * logistic(z[zi::lobe_gamma(j)]);
  }
  return t;
}

TwoLobeParams sharper_lobe_first(const TwoLobeParams& z) {
  TwoLobeParams out = z;
  if (z[zi::lobe_alpha(1)] >= z[zi::lobe_alpha(0)]) return out;  // alpha is increasing in its logit
  auto swap_lobes = [&out](auto index) { std::swap(out[index(0)], out[index(1)]); };
  for (int c = 0; c < 3; ++c) swap_lobes([c](int j) { return zi::lobe_colour(j, c); });
  swap_lobes(zi::lobe_gain);
  swap_lobes(zi::lobe_alpha);
  swap_lobes(zi::lobe_gamma);
  swap_lobes(zi::cos_power);
  swap_lobes(zi::width_grazing);
  return out;
}

Rgb eval_two_lobe(const TwoLobe& t, const Eigen::Vector3d& wi, const Eigen::Vector3d& wo) {
  LobeEvaluator lobes(wi, wo);
  const Rgb d = lobes(EdgeDarkDiffuse{t.diffuse, t.edge});
  const Rgb l0 = lobes(t.lobe[0]), l1 = lobes(t.lobe[1]);
  return {d[0] + l0[0] + l1[0], d[1] + l0[1] + l1[1], d[2] + l0[2] + l1[2]};
}

AnalyticMaterial two_lobe_material(std::string name, const TwoLobeParams& z) {
  const TwoLobe t = two_lobe_from_params(z);
  return AnalyticMaterial(std::move(name), {EdgeDarkDiffuse{t.diffuse, t.edge}, t.lobe[0], t.lobe[1]});
}

}  // namespace brdf::analytic
