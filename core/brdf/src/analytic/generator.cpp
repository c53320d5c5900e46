#include "brdf/analytic/generator.h"

#include <array>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <Eigen/Core>

#include "base/rng.h"
#include "base/units.h"
#include "brdf/analytic/priors.h"
#include "brdf/analytic/two_lobe.h"

namespace brdf::analytic {
namespace {

// Complex refractive indices (n, k) at about 650, 550, 450 nm (Palik; Rakic et al. 1998), approximate.
struct Metal {
  const char* name;
  double n[3], k[3];
};
constexpr Metal kMetals[] = {
    {"gold", {0.18, 0.42, 1.37}, {3.42, 2.35, 1.77}},     {"silver", {0.15, 0.14, 0.13}, {3.98, 3.35, 2.58}},
    {"copper", {0.27, 0.68, 1.22}, {3.61, 2.63, 2.29}},   {"aluminium", {1.50, 0.96, 0.62}, {7.63, 6.42, 5.31}},
    {"chromium", {3.18, 2.76, 2.14}, {3.31, 3.34, 3.22}}, {"iron", {2.87, 2.95, 2.65}, {3.12, 2.93, 2.81}},
    {"nickel", {1.98, 1.82, 1.69}, {3.74, 3.41, 2.98}},   {"brass", {0.44, 0.53, 1.10}, {3.70, 2.76, 1.94}},
};

constexpr const char* kClasses[] = {"matte", "plastic", "metal", "fabric", "retro", "metallic-paint", "satin"};
constexpr int kClassCount = 7;
// Every kHandMadeEvery-th material is one of the hand-made classes, the others are drawn from the
// families fitted to measured materials.
constexpr int kHandMadeEvery = 4;
// Draws use the families' covariances scaled by kPriorSpread^2: a database concentrated nearer the
// families' means gave lower errors on measured materials than the fitted spread itself (docs/model.md).
constexpr double kPriorSpread = 0.5;
constexpr double kMaxAlbedo = 0.95;

// A colour from hue, saturation and value (HSV), hue in [0, 1).
Rgb hsv(double h, double s, double v) {
  const double f = h * 6.0;
  const int i = static_cast<int>(std::floor(f)) % 6;
  const double t = f - std::floor(f);
  const double p = v * (1 - s), q = v * (1 - s * t), u = v * (1 - s * (1 - t));
  switch (i) {
    case 0: return {v, u, p};
    case 1: return {q, v, p};
    case 2: return {p, v, u};
    case 3: return {p, q, v};
    case 4: return {u, p, v};
    default: return {v, p, q};
  }
}

Rgb random_albedo(Rng& r, double v_lo, double v_hi) {
  return hsv(r.uniform(), r.uniform(0.0, 0.9), r.uniform(v_lo, v_hi));
}

Distribution random_distribution(Rng& r) { return r.uniform() < 0.5 ? Distribution::ggx : Distribution::beckmann; }

// Log-uniform roughness.
double random_alpha(Rng& r, double lo, double hi) { return std::exp(r.uniform(std::log(lo), std::log(hi))); }

ConductorFresnel random_metal(Rng& r) {
  const Metal& m = kMetals[r.below(std::size(kMetals))];
  ConductorFresnel f;
  const double jitter = r.uniform(0.9, 1.1);
  for (int c = 0; c < 3; ++c) f.eta[c] = {m.n[c] * jitter, m.k[c] * r.uniform(0.95, 1.05)};
  return f;
}

// The largest directional albedo int f cos_o dw_o over channels and incidences of 0, 45, 70 and 85 deg:
// midpoint rule in t = sin^2 theta_o (cos dw = dt dphi / 2) and phi_o in [0, pi] (symmetric), coarse
// (a very sharp lobe can be under-counted), enough to catch the wide lobes that break energy.
double largest_albedo(const TwoLobe& t) {
  constexpr int kT = 40, kPhi = 40;
  double worst = 0;
  for (double theta_i_deg : {0.0, 45.0, 70.0, 85.0}) {
    const double ti = theta_i_deg * kRadPerDeg;
    const Eigen::Vector3d wi(std::sin(ti), 0.0, std::cos(ti));
    Rgb a{0, 0, 0};
    for (int i = 0; i < kT; ++i)
      for (int j = 0; j < kPhi; ++j) {
        const double s2 = (i + 0.5) / kT, phi = (j + 0.5) * std::numbers::pi / kPhi;
        const double st = std::sqrt(s2), ct = std::sqrt(1.0 - s2);
        const Eigen::Vector3d wo(st * std::cos(phi), st * std::sin(phi), ct);
        const Rgb f = eval_two_lobe(t, wi, wo);
        for (int c = 0; c < 3; ++c) a[c] += f[c] * (1.0 / kT) * (std::numbers::pi / kPhi);
      }
    for (double x : a) worst = std::max(worst, x);
  }
  return worst;
}

// A draw from the fitted families (priors.h): the family by its weight, then z = mean + L u; a draw
// whose albedo exceeds kMaxAlbedo is scaled down to it (the fits of measured materials include wide
// grazing lobes that, drawn at random, can reflect more than they receive).
AnalyticMaterial prior_material(int index, Rng& r) {
  const auto families = fitted_priors();
  double pick = r.uniform();
  std::size_t f = 0;
  while (f + 1 < families.size() && (pick -= families[f].weight) > 0) ++f;
  std::array<double, kTwoLobeParams> u{};
  for (double& x : u) x = kPriorSpread * standard_normal(r);
  char name[64];
  std::snprintf(name, sizeof name, "builtin-%03d-%s", index, families[f].name);
  TwoLobeParams z = draw_from_prior(families[f], u);
  const double albedo = largest_albedo(two_lobe_from_params(z));
  if (albedo > kMaxAlbedo) {
    const double ln_scale = std::log(kMaxAlbedo / albedo);
    for (int c = 0; c < 3; ++c)
      for (int k : {two_lobe_z::diffuse(c), two_lobe_z::lobe_colour(0, c), two_lobe_z::lobe_colour(1, c)}) z[k] += ln_scale;
  }
  return two_lobe_material(name, z);
}

}  // namespace

AnalyticMaterial generate_material(int index, std::uint64_t seed) {
  Rng r(seed * 0x100000001B3ull + static_cast<std::uint64_t>(index) * 0x9E3779B97F4A7C15ull + 1);
  if (index % kHandMadeEvery != 0) return prior_material(index, r);
  const int cls = (index / kHandMadeEvery) % kClassCount;
  std::vector<Lobe> base;
  std::optional<Coating> coat;
  constexpr double deg = kRadPerDeg;
  switch (cls) {
    case 0:  // matte: Lambertian or rough Oren-Nayar
      if (r.uniform() < 0.5)
        base.push_back(Lambertian{random_albedo(r, 0.03, 0.9)});
      else
        base.push_back(OrenNayar{random_albedo(r, 0.03, 0.9), r.uniform(5.0, 40.0) * deg});
      break;
    case 1:  // plastic: diffuse base under a dielectric coat
      base.push_back(Lambertian{random_albedo(r, 0.01, 0.8)});
      coat = Coating{r.uniform(1.35, 1.7), random_distribution(r), random_alpha(r, 0.01, 0.35)};
      break;
    case 2:  // bare metal
      base.push_back(MicrofacetLobe{random_distribution(r), random_alpha(r, 0.01, 0.5), random_metal(r), {1, 1, 1}});
      break;
    case 3:  // fabric: Oren-Nayar plus sheen
      base.push_back(OrenNayar{random_albedo(r, 0.03, 0.8), r.uniform(15.0, 45.0) * deg});
      base.push_back(Sheen{random_albedo(r, 0.05, 0.6), r.uniform(0.3, 1.0)});
      break;
    case 4:  // retro-reflective: diffuse plus a retro lobe, sometimes coated
      base.push_back(Lambertian{random_albedo(r, 0.05, 0.6)});
      base.push_back(Retroreflective{random_albedo(r, 0.05, 1.0), r.uniform(3.0, 15.0) * deg});
      if (r.uniform() < 0.5) coat = Coating{r.uniform(1.4, 1.6), Distribution::ggx, random_alpha(r, 0.05, 0.3)};
      break;
    case 5:  // metallic paint: diffuse and rough metal flakes under a clear coat
      base.push_back(Lambertian{random_albedo(r, 0.01, 0.4)});
      base.push_back(MicrofacetLobe{random_distribution(r), random_alpha(r, 0.1, 0.5), random_metal(r),
                                    random_albedo(r, 0.2, 1.0)});
      coat = Coating{r.uniform(1.4, 1.6), Distribution::ggx, random_alpha(r, 0.01, 0.1)};
      break;
    default:  // satin: diffuse plus a rough Schlick lobe
      base.push_back(Lambertian{random_albedo(r, 0.02, 0.8)});
      base.push_back(MicrofacetLobe{random_distribution(r), random_alpha(r, 0.15, 0.6),
                                    SchlickFresnel{random_albedo(r, 0.02, 0.1)}, {1, 1, 1}});
      break;
  }
  char name[64];
  std::snprintf(name, sizeof name, "builtin-%03d-%s", index, kClasses[cls]);
  return AnalyticMaterial(name, std::move(base), coat);
}

std::vector<AnalyticMaterial> generate_materials(int n, std::uint64_t seed) {
  std::vector<AnalyticMaterial> v;
  v.reserve(static_cast<std::size_t>(std::max(n, 0)));
  for (int i = 0; i < n; ++i) v.push_back(generate_material(i, seed));
  return v;
}

}  // namespace brdf::analytic
