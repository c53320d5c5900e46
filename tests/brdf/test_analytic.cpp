#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "base/rng.h"
#include "base/units.h"
#include "brdf/analytic/fresnel.h"
#include "brdf/analytic/generator.h"
#include "brdf/analytic/microfacet.h"
#include "brdf/material_split.h"
#include "brdf/rusinkiewicz.h"

using namespace brdf::analytic;
using Eigen::Vector3d;

namespace {

Vector3d dir(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// Directional albedo at incidence theta_i: int f cos_o dw_o, midpoint rule in (theta_o, phi_o).
brdf::Rgb albedo(const AnalyticMaterial& m, double theta_i, int n = 200) {
  brdf::Rgb a{0, 0, 0};
  const Vector3d wi = dir(theta_i, 0);
  const double dt = std::numbers::pi / 2 / n, dp = 2 * std::numbers::pi / (2 * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 2 * n; ++j) {
      const double t = (i + 0.5) * dt;
      const Vector3d wo = dir(t, (j + 0.5) * dp);
      const auto f = m.eval_vectors(wi, wo);
      for (int c = 0; c < 3; ++c) a[c] += f[c] * std::cos(t) * std::sin(t) * dt * dp;
    }
  return a;
}

}  // namespace

TEST_CASE("Fresnel equations", "[analytic]") {
  CHECK(fresnel_dielectric(1.0, 1.5) == Approx(0.04));                   // ((n-1)/(n+1))^2
  CHECK(fresnel_dielectric(0.0, 1.5) == Approx(1.0));                    // grazing
  CHECK(fresnel_dielectric(0.5, 1.0 / 1.5) == 1.0);                      // total internal reflection
  CHECK(fresnel_schlick(0.04, 1.0) == Approx(0.04));
  CHECK(fresnel_schlick(0.04, 0.0) == Approx(1.0));
  for (double c = 0.05; c <= 1.0; c += 0.05)
    CHECK(fresnel_conductor(c, {1.5, 0.0}) == Approx(fresnel_dielectric(c, 1.5)).epsilon(1e-9));
  // Gold at normal incidence: ((n-1)^2 + k^2) / ((n+1)^2 + k^2)
  const std::complex<double> au(0.18, 3.42);
  CHECK(fresnel_conductor(1.0, au) == Approx((std::pow(0.18 - 1, 2) + 3.42 * 3.42) / (std::pow(1.18, 2) + 3.42 * 3.42)));
  // Brewster angle: p-polarised reflectance vanishes, unpolarised = rs^2 / 2
  const double cb = std::cos(std::atan(1.5));
  CHECK(fresnel_dielectric(cb, 1.5) < 0.08);
}

TEST_CASE("Microfacet distributions are normalised and Smith masking is bounded", "[analytic]") {
  for (auto d : {Distribution::ggx, Distribution::beckmann})
    for (double alpha : {0.05, 0.2, 0.6}) {
      // int D(h) cos(h) dw = 1
      const int n = 20000;
      double sum = 0;
      for (int i = 0; i < n; ++i) {
        const double t = (i + 0.5) * (std::numbers::pi / 2) / n;
        sum += ndf(d, std::cos(t), alpha) * std::cos(t) * std::sin(t) * (std::numbers::pi / 2 / n) * 2 * std::numbers::pi;
      }
      CAPTURE(alpha, static_cast<int>(d));
      CHECK(sum == Approx(1.0).epsilon(2e-3));
      for (double c = 0.01; c <= 1.0; c += 0.01) {
        const double g = smith_g1(d, c, alpha);
        REQUIRE(g >= 0.0);
        REQUIRE(g <= 1.0 + 1e-12);
      }
      CHECK(smith_g1(d, 1.0, alpha) == Approx(1.0));
    }
}

TEST_CASE("Lambertian albedo integrates to its albedo", "[analytic]") {
  const AnalyticMaterial m("lambert", {Lambertian{{0.2, 0.5, 0.8}}});
  const auto a = albedo(m, 0.7);
  CHECK(a[0] == Approx(0.2).epsilon(1e-3));
  CHECK(a[1] == Approx(0.5).epsilon(1e-3));
  CHECK(a[2] == Approx(0.8).epsilon(1e-3));
}

TEST_CASE("Generated materials: deterministic, reciprocal, energy-conserving and varied", "[analytic]") {
  const auto a = generate_materials(28, 5);
  const auto b = generate_materials(40, 5);
  const auto c = generate_materials(28, 6);
  brdf::Rng rng(1);
  int differ = 0, above = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].name() == b[i].name());
    for (int s = 0; s < 20; ++s) {
      const brdf::HalfDiff hd{rng.uniform(0, 1.4), rng.uniform(0, 1.4), rng.uniform(0, std::numbers::pi)};
      const auto va = a[i].eval(hd), vb = b[i].eval(hd), vc = c[i].eval(hd);
      REQUIRE(va == vb);  // material i does not depend on n
      const auto cp = brdf::normal_cosines(hd);
      if (cp.cos_light > 0 && cp.cos_view > 0) {
        ++above;
        differ += va != vc;
      }
      // Reciprocity: phi_d + 180 deg swaps light and view.
      const auto vr = a[i].eval({hd.theta_h_rad, hd.theta_d_rad, hd.phi_d_rad + std::numbers::pi});
      for (int ch = 0; ch < 3; ++ch) {
        REQUIRE(std::isfinite(va[ch]));
        REQUIRE(va[ch] >= 0.0);
        REQUIRE(vr[ch] == Approx(va[ch]).epsilon(1e-9).margin(1e-12));
      }
    }
  }
  CHECK(above > 100);
  CHECK(differ == above);  // another seed gives other materials
  // Energy: directional albedo at most 1 (small tolerance for quadrature of sharp lobes).
  for (std::size_t i = 0; i < 14; ++i)
    for (double ti : {0.1, 0.8, 1.3}) {
      const auto al = albedo(a[i], ti, 150);
      CAPTURE(a[i].name(), a[i].describe(), ti);
      for (int ch = 0; ch < 3; ++ch) CHECK(al[ch] <= 1.02);
    }
  // Variety: soft and specular materials both present by the Sec. 8 rule.
  const auto rule = brdf::SoftSpecularRule::paper_default();
  int specular = 0;
  for (const auto& m : a) specular += rule.is_specular(rule.ratio(m));
  CHECK(specular >= 6);
  CHECK(specular <= 22);
}

#include "brdf/analytic/ward.h"

TEST_CASE("A Ward fit recovers Ward parameters from its own samples", "[analytic][ward]") {
  const WardParams truth{0.3, 0.08, 0.12};
  brdf::Rng rng(4);
  std::vector<brdf::HalfDiff> dirs;
  std::vector<double> values;
  while (dirs.size() < 25) {
    const brdf::HalfDiff hd{rng.uniform(0, 1.2), rng.uniform(0, 1.2), rng.uniform(0, 3.1)};
    const auto c = brdf::normal_cosines(hd);
    if (c.cos_light < 0.1 || c.cos_view < 0.1) continue;
    dirs.push_back(hd);
    values.push_back(ward_eval(truth, hd));
  }
  const WardParams fit = fit_ward(dirs, values);
  CHECK(fit.rho_d == Approx(truth.rho_d).epsilon(0.05));
  CHECK(fit.rho_s == Approx(truth.rho_s).epsilon(0.1));
  CHECK(fit.alpha == Approx(truth.alpha).epsilon(0.1));
  CHECK(ward_eval(fit, {0.0, 0.0, 0.0}) > 0.0);
  CHECK(ward_eval(fit, {1.5, 1.5, 0.0}) == 0.0);  // below the horizon
}

#include "brdf/analytic/priors.h"
#include "brdf/analytic/two_lobe.h"

TEST_CASE("GTR lobes are normalised for every gamma and reduce to GGX at gamma = 2", "[analytic]") {
  for (double alpha : {0.01, 0.05, 0.2, 0.6})
    for (double gamma : {0.3, 1.0, 1.5, 2.0, 4.0, 12.0, 40.0}) {
      // int D cos dw = 1, in u = cos^2 theta_h with a fine midpoint rule near u = 1 (the peak).
      const int n = 400000;
      double sum = 0;
      for (int i = 0; i < n; ++i) {
        const double u = 1.0 - std::pow((i + 0.5) / n, 3.0);
        const double du = 3.0 * std::pow((i + 0.5) / n, 2.0) / n;
        sum += std::numbers::pi * gtr_ndf(std::sqrt(u), alpha, gamma) * du;  // dw cos = pi du
      }
      CAPTURE(alpha, gamma);
      CHECK(sum == Approx(1.0).epsilon(3e-3));
      REQUIRE(std::isfinite(gtr_ndf(1.0, alpha, gamma)));
    }
  for (double c : {0.2, 0.7, 0.99, 1.0}) CHECK(gtr_ndf(c, 0.1, 2.0) == Approx(ndf(Distribution::ggx, c, 0.1)).epsilon(1e-9));
  // The sharpest, highest-gamma corner of the family stays finite (no 0 / 0 in the normalisation).
  CHECK(std::isfinite(gtr_ndf(1.0, kAlphaMin, 1.0 + kGammaMinusOneMax)));
  CHECK(gtr_ndf(0.9, kAlphaMin, 1.0 + kGammaMinusOneMax) >= 0.0);
}

namespace {
// The shape's factor and alpha scale for cos theta_h and cos theta_d.
double lobe_shape_factor(const LobeShape& s, double cos_theta_h, double cos_theta_d) {
  return shape_factor(s, lobe_shape_angles(cos_theta_h, cos_theta_d));
}
double lobe_alpha_scale(const LobeShape& s, double cos_theta_h, double cos_theta_d) {
  return shape_alpha_scale(s, lobe_shape_angles(cos_theta_h, cos_theta_d));
}
}  // namespace

TEST_CASE("A lobe shape is exp of a piecewise-linear a(u) + b(theta_d), zero at the peak and below 30 deg", "[analytic]") {
  // cos theta_h for u = sqrt(theta_h / 90 deg), cos theta_d for theta_d.
  auto cos_h = [](double u) { return std::cos(u * u * 0.5 * std::numbers::pi); };
  const LobeShape flat;
  for (double u : {0.0, 0.1, 0.5, 1.0})
    for (double td : {0.0, 0.7, 1.5}) CHECK(lobe_shape_factor(flat, cos_h(u), std::cos(td)) == 1.0);
  LobeShape s;
  for (int k = 0; k < kShapeHalfKnots; ++k) s.ln_half[static_cast<std::size_t>(k)] = 0.3 * (k + 1) - 1.0;
  for (int k = 0; k < kShapeDiffKnots; ++k) s.ln_diff[static_cast<std::size_t>(k)] = -0.5 * (k + 1);
  const double cos_d0 = std::cos(0.2);  // below the first theta_d knot: b = 0
  CHECK(lobe_shape_factor(s, 1.0, cos_d0) == Approx(1.0));  // a(0) = 0: the peak keeps the lobe's colour
  for (int k = 1; k <= kShapeHalfKnots; ++k) {
    CAPTURE(k);
    CHECK(lobe_shape_factor(s, cos_h(kShapeHalfU[static_cast<std::size_t>(k)]), cos_d0) ==
          Approx(std::exp(s.ln_half[static_cast<std::size_t>(k - 1)])).epsilon(1e-9));
  }
  // Halfway between two knots of a: the mean of their logs.
  const double mid = 0.5 * (kShapeHalfU[2] + kShapeHalfU[3]);
  CHECK(std::log(lobe_shape_factor(s, cos_h(mid), cos_d0)) == Approx(0.5 * (s.ln_half[1] + s.ln_half[2])).epsilon(1e-9));
  // b at its knots (theta_h = 0, so a = 0), and zero up to the first one.
  CHECK(lobe_shape_factor(s, 1.0, std::cos(kShapeDiffRad[0] - 1e-6)) == Approx(1.0));
  for (int k = 1; k <= kShapeDiffKnots; ++k)
    CHECK(lobe_shape_factor(s, 1.0, std::cos(kShapeDiffRad[static_cast<std::size_t>(k)])) ==
          Approx(std::exp(s.ln_diff[static_cast<std::size_t>(k - 1)])).epsilon(1e-6));
  // a and b add in the log.
  const double both = lobe_shape_factor(s, cos_h(kShapeHalfU[4]), std::cos(kShapeDiffRad[2]));
  CHECK(std::log(both) == Approx(s.ln_half[3] + s.ln_diff[1]).epsilon(1e-6));
}

TEST_CASE("A lobe's width changes with theta_d above 30 deg by exp(w r), r rising to 1 at 90 deg", "[analytic]") {
  LobeShape s;
  s.ln_width_grazing = 0.8;
  CHECK(lobe_alpha_scale(s, 0.9, std::cos(kShapeDiffRad[0] - 1e-6)) == 1.0);
  CHECK(lobe_alpha_scale(s, 0.9, std::cos(brdf::deg_to_rad(60.0))) == Approx(std::exp(0.4)).epsilon(1e-9));
  CHECK(lobe_alpha_scale(s, 0.9, 0.0) == Approx(std::exp(0.8)).epsilon(1e-9));
  CHECK(lobe_shape_factor(s, 0.9, 0.5) == 1.0);  // flat knots: the width does not enter the factor
  // In a lobe: D is that of the scaled alpha, normalised.
  GtrLobe plain;
  plain.alpha = 0.1, plain.gamma = 2.0, plain.fresnel = SchlickFresnel{{1, 1, 1}};
  plain.shape = LobeShape{};
  GtrLobe wide = plain;
  wide.shape->ln_width_grazing = 0.8;
  const double th = 0.1, td = brdf::deg_to_rad(75.0);
  const brdf::LightView lv = brdf::to_light_view(brdf::HalfDiff{th, td, 0.5 * std::numbers::pi});
  const double scale = std::exp(0.8 * 0.75);
  const double ratio = gtr_ndf(std::cos(th), 0.1 * scale, 2.0) / gtr_ndf(std::cos(th), 0.1, 2.0);
  CHECK(eval_lobe(wide, lv.light, lv.view)[0] == Approx(ratio * eval_lobe(plain, lv.light, lv.view)[0]).epsilon(1e-9));
  const brdf::LightView near = brdf::to_light_view(brdf::HalfDiff{th, brdf::deg_to_rad(20.0), 0.5 * std::numbers::pi});
  CHECK(eval_lobe(wide, near.light, near.view)[0] == eval_lobe(plain, near.light, near.view)[0]);
}

TEST_CASE("Lobes evaluated together share their geometry and equal eval_lobe's values to the bit", "[analytic]") {
  GtrLobe a;
  a.alpha = 0.05, a.gamma = 1.5, a.cos_power = 0.7;
  a.shape = LobeShape{};
  for (int k = 0; k < kShapeHalfKnots; ++k) a.shape->ln_half[static_cast<std::size_t>(k)] = 0.3 * k - 1.0;
  for (int k = 0; k < kShapeDiffKnots; ++k) a.shape->ln_diff[static_cast<std::size_t>(k)] = 0.5 - 0.2 * k;
  a.shape->ln_width_grazing = 0.6;
  GtrLobe same = a;  // the same knots, another width and roughness: the factor is shared
  same.alpha = 0.3, same.shape->ln_width_grazing = -1.0;
  GtrLobe other = a;  // other knots: its factor must not be taken from the lobe before
  for (double& v : other.shape->ln_half) v += 0.5;
  const std::vector<Lobe> lobes = {EdgeDarkDiffuse{{0.3, 0.2, 0.1}, 0.4}, a, same, other, Sheen{{0.1, 0.1, 0.1}, 0.4},
                                   MicrofacetLobe{}, other, a};
  brdf::Rng rng(5);
  int valid = 0, differs = 0;
  for (int i = 0; i < 2000; ++i) {
    const brdf::LightView lv = brdf::to_light_view({rng.uniform(0, 1.5), rng.uniform(0, 1.5), rng.uniform(0, 6.28)});
    if (lv.light.z() <= 0.01 || lv.view.z() <= 0.01) continue;
    ++valid;
    LobeEvaluator together(lv.light, lv.view);
    for (const Lobe& l : lobes) {
      const brdf::Rgb got = together(l), want = eval_lobe(l, lv.light, lv.view);
      for (int c = 0; c < 3; ++c) REQUIRE(got[c] == want[c]);
    }
    differs += eval_lobe(other, lv.light, lv.view)[0] != eval_lobe(a, lv.light, lv.view)[0];
  }
  CHECK(valid > 500);
  CHECK(differs == valid);  // the other knots give another factor everywhere
}

TEST_CASE("The two-lobe family's shape multiplies both lobes and leaves the diffuse base alone", "[analytic]") {
  namespace zi = two_lobe_z;
  TwoLobeParams z{};
  for (int c = 0; c < 3; ++c)
    z[zi::diffuse(c)] = std::log(0.2), z[zi::lobe_colour(0, c)] = std::log(0.4), z[zi::lobe_colour(1, c)] = std::log(0.04);
  z[zi::lobe_alpha(0)] = -2.0, z[zi::lobe_alpha(1)] = 0.5;
  const TwoLobeParams plain = z;
  z[zi::shape_half(3)] = 1.2;          // at u = kShapeHalfU[4]
  z[zi::shape_diff(kShapeDiffKnots - 1)] = 9.0;  // beyond the bound: clamped
  const TwoLobe t = two_lobe_from_params(z), p = two_lobe_from_params(plain);
  REQUIRE(t.lobe[0].shape.has_value());
  CHECK(t.lobe[1].shape->ln_half == t.lobe[0].shape->ln_half);
  CHECK(t.lobe[0].shape->ln_diff[kShapeDiffKnots - 1] == kShapeLnBound);
  CHECK(two_lobe_param_range(zi::shape_half(0)).hi == kShapeLnBound);
  CHECK(two_lobe_param_range(zi::width_grazing(1)).hi == kWidthLnBound);
  CHECK(t.lobe[0].shape->ln_width_grazing == 0.0);
  // Light and view about a half vector at that knot's theta_h, theta_d small: lobes x e^1.2, diffuse unchanged.
  const double th = kShapeHalfU[4] * kShapeHalfU[4] * 0.5 * std::numbers::pi;
  const Vector3d wi = dir(th + 0.05, 0), wo = dir(th - 0.05, 0);  // h at theta_h = th, theta_d = 0.05
  const brdf::Rgb shaped = eval_two_lobe(t, wi, wo), unshaped = eval_two_lobe(p, wi, wo);
  const brdf::Rgb diffuse = eval_lobe(EdgeDarkDiffuse{p.diffuse, p.edge}, wi, wo);
  for (int c = 0; c < 3; ++c)
    CHECK(shaped[c] - diffuse[c] == Approx(std::exp(1.2) * (unshaped[c] - diffuse[c])).epsilon(1e-6));
}

TEST_CASE("Two-lobe parameters: colours at normal incidence, smooth bounds, grazing gain", "[analytic]") {
  namespace zi = two_lobe_z;
  TwoLobeParams z{};
  z[zi::diffuse(0)] = std::log(0.3), z[zi::diffuse(1)] = std::log(0.2), z[zi::diffuse(2)] = std::log(0.1);
  for (int c = 0; c < 3; ++c) z[zi::lobe_colour(0, c)] = std::log(0.5), z[zi::lobe_colour(1, c)] = std::log(0.05);
  z[zi::lobe_gain(0)] = std::log(20.0), z[zi::lobe_gain(1)] = std::log(0.5);
  z[zi::lobe_alpha(0)] = -1e3, z[zi::lobe_alpha(1)] = 1e3;  // roughness at its bounds
  z[zi::lobe_gamma(0)] = 0.0, z[zi::lobe_gamma(1)] = 0.0;
  const TwoLobe t = two_lobe_from_params(z);
  CHECK(t.diffuse[0] == Approx(0.3));
  CHECK(t.lobe[0].alpha == Approx(kAlphaMin));
  CHECK(t.lobe[1].alpha == Approx(kAlphaMax));
  CHECK(t.lobe[0].gamma == Approx(1.0 + 0.5 * (kGammaMinusOneMin + kGammaMinusOneMax)));
  // s_j = tint F(1): the lobe's colour at normal incidence; F(0) / F(1) = g_j.
  const auto f0 = std::get<SchlickFresnel>(t.lobe[0].fresnel).f0[0];
  CHECK(t.lobe[0].tint[1] * fresnel_schlick(f0, 1.0) == Approx(0.5));
  CHECK(fresnel_schlick(f0, 0.0) / fresnel_schlick(f0, 1.0) == Approx(20.0));
  const auto f1 = std::get<SchlickFresnel>(t.lobe[1].fresnel).f0[0];
  CHECK(fresnel_schlick(f1, 0.0) / fresnel_schlick(f1, 1.0) == Approx(0.5));  // falls off at grazing
  const AnalyticMaterial m = two_lobe_material("t", z);
  const auto v = m.eval_vectors(dir(0.3, 0), dir(0.3, std::numbers::pi));
  for (double x : v) CHECK((std::isfinite(x) && x > 0));
}

TEST_CASE("Listing a two-lobe material's sharper lobe first changes no value", "[analytic]") {
  namespace zi = two_lobe_z;
  TwoLobeParams z{};
  for (int c = 0; c < 3; ++c) {
    z[zi::diffuse(c)] = std::log(0.05 * (c + 1));
    z[zi::lobe_colour(0, c)] = -2.0 - 0.2 * c;  // lobe 0: broad
    z[zi::lobe_colour(1, c)] = 0.5 - 0.2 * c;   // lobe 1: sharp
  }
  z[zi::lobe_gain(0)] = 3.0, z[zi::lobe_alpha(0)] = 1.0, z[zi::lobe_gamma(0)] = -2.0, z[zi::cos_power(0)] = 2.0;
  z[zi::lobe_gain(1)] = 0.5, z[zi::lobe_alpha(1)] = -3.5, z[zi::lobe_gamma(1)] = -3.0, z[zi::cos_power(1)] = 0.5;
  z[zi::edge()] = -1.0;
  z[zi::shape_half(1)] = 0.8, z[zi::shape_diff(2)] = -1.5;  // shared by the lobes: it stays where it is
  z[zi::width_grazing(0)] = 0.6, z[zi::width_grazing(1)] = -0.4;  // each lobe's width ramp moves with it
  const TwoLobeParams s = sharper_lobe_first(z);
  CHECK(two_lobe_from_params(s).lobe[0].alpha < two_lobe_from_params(s).lobe[1].alpha);
  CHECK(sharper_lobe_first(s) == s);
  const AnalyticMaterial a = two_lobe_material("as given", z), b = two_lobe_material("sharper first", s);
  for (double ti : {0.1, 0.6, 1.2})
    for (double to : {0.05, 0.7, 1.4})
      for (double phi : {0.0, 2.0, std::numbers::pi}) {
        const brdf::Rgb u = a.eval_vectors(dir(ti, 0), dir(to, phi)), v = b.eval_vectors(dir(ti, 0), dir(to, phi));
        for (int c = 0; c < 3; ++c) CHECK(v[c] == Approx(u[c]).epsilon(1e-12));
      }
}

TEST_CASE("The fitted family priors are proper distributions", "[analytic]") {
  const auto families = fitted_priors();
  REQUIRE(families.size() >= 2);
  double weight = 0;
  int members = 0;
  for (const FamilyPrior& f : families) {
    CAPTURE(f.name);
    weight += f.weight;
    members += f.members;
    CHECK(f.members >= 2);
    for (int r = 0; r < kTwoLobeParams; ++r) {
      CHECK(std::isfinite(f.mean[static_cast<std::size_t>(r)]));
      CHECK(f.chol[chol_index(r, r)] > 0.0);  // positive definite
      for (int q = 0; q < r; ++q) CHECK(std::isfinite(f.chol[chol_index(r, q)]));  // only L's lower triangle is stored
    }
    std::array<double, kTwoLobeParams> u{};
    CHECK(draw_from_prior(f, u) == f.mean);
  }
  CHECK(weight == Approx(1.0));
  CHECK(members >= 50);
}

TEST_CASE("The built-in database mixes drawn families with the hand-made classes", "[analytic]") {
  const auto a = generate_materials(40, 1);
  int hand = 0, drawn = 0;
  for (const auto& m : a) {
    bool from_family = false;
    for (const FamilyPrior& f : fitted_priors()) from_family |= m.name().find(f.name) != std::string::npos;
    (from_family ? drawn : hand) += 1;
    if (from_family) {
      REQUIRE(m.base().size() == 3);
      CHECK(std::holds_alternative<GtrLobe>(m.base()[1]));
    }
  }
  CHECK(hand == 10);
  CHECK(drawn == 30);
}
