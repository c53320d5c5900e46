// QC arithmetic: CIEDE2000 against Sharma, Wu and Dalal (2005), the gloss standard's Fresnel reflectance,
// the aperture integrals, the prediction from a model and the decision rule.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/LU>

#include "base/rng.h"
#include "base/units.h"
#include "brdf/analytic/two_lobe.h"
#include "brdf/analytic/material.h"
#include "brdf/instrument_geometry.h"
#include "qc/colour.h"
#include "qc/difference_scale.h"
#include "qc/figures.h"
#include "qc/posterior_precision.h"
#include "qc/prediction.h"
#include "qc/verdict.h"
#include "small_model.h"

using namespace brdf::qc;

namespace {

// Sharma, Wu and Dalal 2005, Table 1: L1 a1 b1 L2 a2 b2 dE00.
constexpr double kSharma[34][7] = {
    {50.0000, 2.6772, -79.7751, 50.0000, 0.0000, -82.7485, 2.0425},
    {50.0000, 3.1571, -77.2803, 50.0000, 0.0000, -82.7485, 2.8615},
    {50.0000, 2.8361, -74.0200, 50.0000, 0.0000, -82.7485, 3.4412},
    {50.0000, -1.3802, -84.2814, 50.0000, 0.0000, -82.7485, 1.0000},
    {50.0000, -1.1848, -84.8006, 50.0000, 0.0000, -82.7485, 1.0000},
    {50.0000, -0.9009, -85.5211, 50.0000, 0.0000, -82.7485, 1.0000},
    {50.0000, 0.0000, 0.0000, 50.0000, -1.0000, 2.0000, 2.3669},
    {50.0000, -1.0000, 2.0000, 50.0000, 0.0000, 0.0000, 2.3669},
    {50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0009, 7.1792},
    {50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0010, 7.1792},
    {50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0011, 7.2195},
    {50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0012, 7.2195},
    {50.0000, -0.0010, 2.4900, 50.0000, 0.0009, -2.4900, 4.8045},
    {50.0000, -0.0010, 2.4900, 50.0000, 0.0010, -2.4900, 4.8045},
    {50.0000, -0.0010, 2.4900, 50.0000, 0.0011, -2.4900, 4.7461},
    {50.0000, 2.5000, 0.0000, 50.0000, 0.0000, -2.5000, 4.3065},
    {50.0000, 2.5000, 0.0000, 73.0000, 25.0000, -18.0000, 27.1492},
    {50.0000, 2.5000, 0.0000, 61.0000, -5.0000, 29.0000, 22.8977},
    {50.0000, 2.5000, 0.0000, 56.0000, -27.0000, -3.0000, 31.9030},
    {50.0000, 2.5000, 0.0000, 58.0000, 24.0000, 15.0000, 19.4535},
    {50.0000, 2.5000, 0.0000, 50.0000, 3.1736, 0.5854, 1.0000},
    {50.0000, 2.5000, 0.0000, 50.0000, 3.2972, 0.0000, 1.0000},
    {50.0000, 2.5000, 0.0000, 50.0000, 1.8634, 0.5757, 1.0000},
    {50.0000, 2.5000, 0.0000, 50.0000, 3.2592, 0.3350, 1.0000},
    {60.2574, -34.0099, 36.2677, 60.4626, -34.1751, 39.4387, 1.2644},
    {63.0109, -31.0961, -5.8663, 62.8187, -29.7946, -4.0864, 1.2630},
    {61.2901, 3.7196, -5.3901, 61.4292, 2.2480, -4.9620, 1.8731},
    {35.0831, -44.1164, 3.7933, 35.0232, -40.0716, 1.5901, 1.8645},
    {22.7233, 20.0904, -46.6940, 23.0331, 14.9730, -42.5619, 2.0373},
    {36.4612, 47.8580, 18.3852, 36.2715, 50.5065, 21.2231, 1.4146},
    {90.8027, -2.0831, 1.4410, 91.1528, -1.6435, 0.0447, 1.4441},
    {90.9257, -0.5406, -0.9208, 88.6381, -0.8985, -0.7239, 1.5381},
    {6.7747, -0.2908, -2.4247, 5.8714, -0.0985, -2.2286, 0.6377},
    {2.0776, 0.0795, -1.1350, 0.9033, -0.0636, -0.5514, 0.9082},
};

// The gloss integral of qc/figures.h by a much finer midpoint rule, written out independently.
// The small model, the QC design, its predictor and 60 members: what the prediction tests share.
struct PredictionRig {
  test::SmallModel& s = test::small();
  Design design;
  Predictor p{s.model, design};
  PosteriorOptions po = [] {
    PosteriorOptions o;
    o.members = 60;
    return o;
  }();
};

// The summed widths of the six dE00 intervals.
double colour_width(const Assessment& a) {
  double w = 0;
  for (std::size_t k = 0; k < 6; ++k) w += a.criteria[k].high - a.criteria[k].low;
  return w;
}

double fine_gloss_gu(const brdf::Material& m, const GlossGeometry& g, int ns, int nr) {
  const double d = brdf::kRadPerDeg, theta = g.angle_deg * d;
  double flux = 0, incident = 0;
  for (int i = 0; i < ns; ++i)
    for (int j = 0; j < ns; ++j) {
      const double u = g.source_in_plane_deg * d * ((i + 0.5) / ns - 0.5), v = g.source_perpendicular_deg * d * ((j + 0.5) / ns - 0.5);
      const Eigen::Vector3d l(std::sin(theta + u) * std::cos(v), std::sin(v), std::cos(theta + u) * std::cos(v));
      incident += l.z() * std::cos(v);
      for (int a = 0; a < nr; ++a)
        for (int b = 0; b < nr; ++b) {
          const double ur = g.receptor_in_plane_deg * d * ((a + 0.5) / nr - 0.5);
          const double vr = g.receptor_perpendicular_deg * d * ((b + 0.5) / nr - 0.5);
          const Eigen::Vector3d o(-std::sin(theta + ur) * std::cos(vr), std::sin(vr), std::cos(theta + ur) * std::cos(vr));
          const brdf::Rgb f = m.eval(brdf::from_light_view(l, o).hd);
          const double dv = std::cos(vr) * g.receptor_in_plane_deg * d * g.receptor_perpendicular_deg * d / (nr * nr);
          flux += std::cos(v) * l.z() * o.z() * dv * (0.2126 * f[0] + 0.7152 * f[1] + 0.0722 * f[2]);
        }
    }
  return 100 * flux / incident / fresnel_unpolarised(std::cos(theta), kBlackGlassIndex);
}

Figures flat_figures(double l, double gloss) {
  Figures f;
  for (auto& lab : f.lab) lab = {l, 0, 0};
  f.gloss_gu.fill(gloss);
  return f;
}

}  // namespace

TEST_CASE("CIEDE2000 reproduces the 34 test pairs of Sharma, Wu and Dalal (2005) to their 4 decimals", "[qc]") {
  for (const auto& p : kSharma) {
    const Lab a{p[0], p[1], p[2]}, b{p[3], p[4], p[5]};
    INFO("pair " << p[0] << " " << p[1] << " " << p[2] << " / " << p[3] << " " << p[4] << " " << p[5]);
    CHECK(ciede2000(a, b) == Approx(p[6]).margin(5e-5));
    CHECK(ciede2000(b, a) == Approx(p[6]).margin(5e-5));
  }
  CHECK(ciede2000({50, 10, -3}, {50, 10, -3}) == 0.0);
}

TEST_CASE("CIELAB of reflectance factors: the white diffuser is L* 100 and neutral, 18% grey is L* 49.5", "[qc]") {
  const Lab white = lab_of_xyz(xyz_of_reflectance_factor({1, 1, 1}));
  CHECK(white.L == Approx(100).margin(1e-3));
  CHECK(white.a == Approx(0).margin(2e-3));
  CHECK(white.b == Approx(0).margin(2e-3));
  const Lab grey = lab_of_xyz(xyz_of_reflectance_factor({0.18, 0.18, 0.18}));
  CHECK(grey.L == Approx(116 * std::cbrt(0.18) - 16).margin(1e-6));
  CHECK(std::abs(grey.a) < 2e-3);
  const Lab red = lab_of_xyz(xyz_of_reflectance_factor({0.5, 0.05, 0.05}));
  CHECK(red.a > 40);
  CHECK(red.b > 10);
}

TEST_CASE("The black glass standard (n = 1.567) reflects 4.91 %, 10.0 % and 61.9 % at 20, 60 and 85 deg", "[qc]") {
  const double n = kBlackGlassIndex;
  CHECK(fresnel_unpolarised(1.0, n) == Approx(std::pow((n - 1) / (n + 1), 2)).epsilon(1e-12));
  CHECK(fresnel_unpolarised(std::cos(brdf::deg_to_rad(20)), n) == Approx(0.0491).margin(5e-5));
  CHECK(fresnel_unpolarised(std::cos(brdf::deg_to_rad(60)), n) == Approx(0.1000).margin(5e-4));
  CHECK(fresnel_unpolarised(std::cos(brdf::deg_to_rad(85)), n) == Approx(0.619).margin(5e-4));
  CHECK(fresnel_unpolarised(0.0, n) == Approx(1.0));
}

TEST_CASE("The multi-angle geometry puts -15 deg beyond the mirror direction and 45 deg at the normal", "[qc]") {
  const double ill = brdf::deg_to_rad(45);
  const Eigen::Vector3d l = colour_light(ill);
  const Eigen::Vector3d mirror(-l.x(), -l.y(), l.z());
  CHECK((aspecular_view(ill, 0) - mirror).norm() < 1e-12);
  CHECK(aspecular_view(ill, brdf::deg_to_rad(45)).z() == Approx(1.0));
  CHECK(aspecular_view(ill, brdf::deg_to_rad(-15)).x() < mirror.x());  // further from the light
  CHECK(aspecular_view(ill, brdf::deg_to_rad(110)).x() > 0);           // on the light's side
}

TEST_CASE("Gloss of a white diffuser and of a glossy dielectric agree with a fine integration", "[qc]") {
  const Design design;
  const brdf::analytic::AnalyticMaterial white("white", {brdf::analytic::Lambertian{{1, 1, 1}}});
  const Figures fw = figures_of(white, design);
  for (std::size_t g = 0; g < kGlossGeometries.size(); ++g) {
    INFO("geometry " << kGlossGeometries[g].angle_deg);
    CHECK(fw.gloss_gu[g] == Approx(fine_gloss_gu(white, kGlossGeometries[g], 5, 61)).epsilon(2e-3));
  }
  CHECK(fw.gloss_gu[1] == Approx(2.49).margin(0.02));  // 100 cos 60 * 4.4 x 11.7 deg^2 / (pi 0.1001)
  // A glossy black dielectric (a clear coat over black): tens of gloss units at 60 deg.
  brdf::analytic::MicrofacetLobe lobe;
  lobe.alpha = 0.05;
  lobe.fresnel = brdf::analytic::DielectricFresnel{kBlackGlassIndex};
  const brdf::analytic::AnalyticMaterial glossy("glossy", {lobe});
  const Figures fg = figures_of(glossy, design);
  for (std::size_t g = 0; g < kGlossGeometries.size(); ++g) {
    INFO("geometry " << kGlossGeometries[g].angle_deg);
    CHECK(fg.gloss_gu[g] == Approx(fine_gloss_gu(glossy, kGlossGeometries[g], 7, 45)).epsilon(0.025));
  }
  CHECK(fg.gloss_gu[1] > 10);
  CHECK(fg.gloss_gu[1] < 100);
}

TEST_CASE("The decision rule: pass, fail and undecided from the ensemble's interval", "[qc]") {
  Tolerances t;
  t.delta_e00.fill(std::nullopt);
  t.gloss_gu.fill(std::nullopt);
  t.gloss_gu[1] = 5.0;
  const Ensemble ref = exact_ensemble(flat_figures(50, 80), 1);
  auto part = [](double gloss, double spread) {
    Ensemble e{flat_figures(50, gloss), {}};
    for (int i = 0; i < 41; ++i) e.members.push_back(flat_figures(50, gloss + spread * (i - 20) / 20.0));
    return e;
  };
  CHECK(assess(part(82, 1), ref, t).verdict == Verdict::pass);       // |d| in [1, 3]
  CHECK(assess(part(90, 1), ref, t).verdict == Verdict::fail);       // |d| in [9, 11]
  CHECK(assess(part(84, 2), ref, t).verdict == Verdict::undecided);  // |d| in [2, 6]
  const Assessment a = assess(part(84, 2), ref, t);
  REQUIRE(a.criteria.size() == 9);
  CHECK(a.criteria[7].name == "gloss@60");
  CHECK(*a.criteria[7].margin() == Approx(1.0));
  CHECK(a.criteria[7].state == Verdict::undecided);
  CHECK(!a.criteria[0].tolerance);
  // Nothing checked: never a pass.
  t.gloss_gu[1].reset();
  CHECK(assess(part(80, 0), ref, t).verdict == Verdict::undecided);
}

TEST_CASE("Predicted figures and their posterior ensemble: more samples narrow the interval, paired draws cancel, scans' noise adds", "[qc]") {
  const PredictionRig rig;
  const auto& [s, design, p, po] = rig;
  auto width = [&](int n) {
    const auto samples = test::samples_of(s.mats[4], n, 7);
    const brdf::Reconstruction r = brdf::reconstruct(s.model, samples, {});
    const Ensemble e = ensemble(p, r, po);
    return colour_width(assess(e, exact_ensemble(figures_of(s.mats[4], design), 1), default_tolerances()));
  };
  const double w2 = width(2), w40 = width(40);
  CHECK(w40 < 0.5 * w2);
  // The model reproduces a training material from many samples: its figures are close to the truth's.
  const auto samples = test::samples_of(s.mats[2], 40, 9);
  const brdf::Reconstruction r = brdf::reconstruct(s.model, samples, {});
  const Figures truth = figures_of(s.mats[2], design), rec = p.figures(r);
  CHECK(ciede2000(truth.lab[3], rec.lab[3]) < 1.0);
  const Ensemble e = ensemble(p, r, po);
  REQUIRE(e.members.size() == 60);
  // A different material fails on colour; the same reconstruction against itself, drawn alike, passes
  // with a zero-width interval.
  const Assessment other = assess(e, exact_ensemble(figures_of(s.mats[7], design), 1), default_tolerances());
  CHECK(other.verdict == Verdict::fail);
  const Assessment same = assess(e, ensemble(p, r, po), default_tolerances());
  CHECK(same.verdict == Verdict::pass);
  CHECK(same.criteria[3].high == Approx(0.0).margin(1e-9));
  // Other draws do not pair: the interval opens.
  PosteriorOptions other_seed = po;
  other_seed.seed = 2;
  const Assessment unpaired = assess(e, ensemble(p, r, other_seed), default_tolerances());
  CHECK(unpaired.criteria[3].high > 0.0);
  // With measurement sigmas, another scan's noise stream opens the interval by the noise alone (what the
  // model misses and what no sample constrains stay shared): less than other draws of everything.
  auto noisy = samples;
  for (auto& x : noisy) x.sigma = brdf::Rgb{0.05 * x.rgb[0], 0.05 * x.rgb[1], 0.05 * x.rgb[2]};
  const brdf::Reconstruction rn = brdf::reconstruct(s.model, noisy, {});
  const Ensemble en = ensemble(p, rn, po);
  PosteriorOptions other_scan = po;
  other_scan.noise_stream = 1;
  other_seed.noise_stream = 1;
  CHECK(assess(en, ensemble(p, rn, po), default_tolerances()).criteria[3].high == Approx(0.0).margin(1e-9));
  const double scan_high = assess(en, ensemble(p, rn, other_scan), default_tolerances()).criteria[3].high;
  const double seed_high = assess(en, ensemble(p, rn, other_seed), default_tolerances()).criteria[3].high;
  CHECK(scan_high > 0.0);
  CHECK(scan_high < seed_high);
}

TEST_CASE("The difference scale: 0 for the same material and a tint, growing with a change of shape, noise taken out", "[qc]") {
  auto& s = test::small();
  // The first material with a microfacet lobe, whose roughness a change of finish scales.
  const auto rough_lobe = [](const brdf::analytic::Lobe& l) {
    return std::holds_alternative<brdf::analytic::GtrLobe>(l) || std::holds_alternative<brdf::analytic::MicrofacetLobe>(l);
  };
  const auto& m = *std::find_if(s.mats.begin(), s.mats.end(), [&](const auto& x) {
    return std::any_of(x.base().begin(), x.base().end(), rough_lobe);
  });
  const auto part = test::samples_of(m, 20, 3);
  auto at = [&](const brdf::Material& x, double noise, std::uint64_t seed) {
    brdf::Rng rng(seed);
    std::vector<brdf::Sample> out;
    for (const auto& p : part) {
      brdf::Sample q{p.direction, x.eval(p.direction), std::nullopt};
      if (noise > 0) {
        q.sigma = brdf::Rgb{};
        for (int c = 0; c < 3; ++c) {
          (*q.sigma)[c] = noise * q.rgb[c];
          q.rgb[c] *= 1 + noise * brdf::standard_normal(rng);
        }
      }
      out.push_back(q);
    }
    return out;
  };
  CHECK(difference_scale(s.model, part, part) == 0.0);
  // A tint scales the values per channel: a constant per channel in the mapped domain, taken out.
  auto tinted = part;
  for (auto& x : tinted) x.rgb = {1.1 * x.rgb[0], x.rgb[1], 0.9 * x.rgb[2]};
  CHECK(difference_scale(s.model, tinted, part) < 0.05);
  // Two noisy scans of one material: what differs is their noise, which the sigmas say.
  const auto a = at(m, 0.03, 1), b = at(m, 0.03, 2);
  CHECK(difference_scale(s.model, a, b) < 0.05);
  auto unsaid = a;
  for (auto& x : unsaid) x.sigma.reset();
  auto unsaid_b = b;
  for (auto& x : unsaid_b) x.sigma.reset();
  CHECK(difference_scale(s.model, unsaid, unsaid_b) > difference_scale(s.model, a, b));
  // Other materials: the further the shape, the larger; a material against itself at the scale of the
  // training spread is about 1.
  double previous = 0;
  for (const double rough : {1.3, 2.0, 4.0}) {
    std::vector<brdf::analytic::Lobe> base = m.base();
    for (auto& l : base)
      if (auto* g = std::get_if<brdf::analytic::GtrLobe>(&l)) g->alpha = std::min(g->alpha * rough, brdf::analytic::kAlphaMax);
      else if (auto* f = std::get_if<brdf::analytic::MicrofacetLobe>(&l)) f->alpha = std::min(f->alpha * rough, 1.0);
    const brdf::analytic::AnalyticMaterial rougher("rougher", std::move(base), m.coating());
    const double lambda = difference_scale(s.model, at(rougher, 0, 0), part);
    CAPTURE(rough, lambda);
    CHECK(lambda > previous);
    previous = lambda;
  }
  const double other = difference_scale(s.model, at(&m == &s.mats[7] ? s.mats[8] : s.mats[7], 0, 0), part);
  CHECK(other > 0.3);
  CHECK(other < 3.0);
  CHECK(difference_scale(s.model, std::span(part).first(1), std::span(part).first(1)) == 0.0);
}

TEST_CASE("A difference scale adds the part's own misfit to a paired comparison, in proportion", "[qc]") {
  const PredictionRig rig;
  const auto& [s, design, p, po] = rig;
  const auto samples = test::samples_of(s.mats[3], 20, 5);
  const brdf::Reconstruction r = brdf::reconstruct(s.model, samples, {});
  const Ensemble reference = ensemble(p, r, po);
  auto width_at = [&](double lambda) {
    PosteriorOptions own = po;
    own.difference_scale = lambda;
    return colour_width(assess(ensemble(p, r, own), reference, default_tolerances()));
  };
  // 0: the draws pair exactly (the same reconstruction: a zero-width interval), as without the option.
  CHECK(width_at(0) == Approx(0.0).margin(1e-9));
  const double w_small = width_at(0.02), w_large = width_at(0.2);
  CHECK(w_small > 0);
  CHECK(w_large > 4 * w_small);
}

TEST_CASE("The posterior precision's solve equals the dense inverse, by Woodbury below K samples and by Cholesky above", "[qc]") {
  const Eigen::Index K = 12;
  brdf::Rng rng(5);
  // A prior precision that couples only the three channels of each component (index c K + j).
  Eigen::MatrixXd lambda = Eigen::MatrixXd::Zero(3 * K, 3 * K);
  for (Eigen::Index j = 0; j < K; ++j) {
    Eigen::Matrix3d m;
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 3; ++d) m(c, d) = rng.uniform(-1.0, 1.0);
    const Eigen::Matrix3d spd = m * m.transpose() + 0.5 * Eigen::Matrix3d::Identity();
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 3; ++d) lambda(c * K + j, d * K + j) = spd(c, d);
  }
  for (const Eigen::Index n : {Eigen::Index(1), Eigen::Index(5), K - 1, K, 3 * K}) {
    Eigen::MatrixXd a(n, K), d_inv(n, 3), x(3 * K, 4);
    for (Eigen::Index i = 0; i < a.size(); ++i) a(i) = rng.uniform(-2.0, 2.0);
    for (Eigen::Index i = 0; i < d_inv.size(); ++i) d_inv(i) = rng.uniform(0.1, 50.0);
    for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = rng.uniform(-1.0, 1.0);
    Eigen::MatrixXd p = lambda;
    for (int c = 0; c < 3; ++c) p.block(c * K, c * K, K, K) += a.transpose() * d_inv.col(c).asDiagonal() * a;
    const Eigen::MatrixXd want = p.inverse() * x;
    const PosteriorPrecision solver(lambda, a, d_inv);
    CAPTURE(n);
    CHECK(solver.woodbury() == (n < K));
    CHECK((solver.solve(x) - want).norm() <= 1e-9 * want.norm());
  }
}
