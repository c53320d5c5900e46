#include "qc/figures.h"

#include <cmath>
#include <numbers>

#include "base/units.h"
#include "brdf/instrument_geometry.h"

namespace brdf::qc {

Design::Design() {
  const double illumination = kColourIlluminationDeg * kRadPerDeg;
  for (double a : kAspecularDeg)
    directions_.push_back(from_light_view(colour_light(illumination), aspecular_view(illumination, a * kRadPerDeg)).hd);
  for (std::size_t g = 0; g < kGlossGeometries.size(); ++g) {
    const GlossGeometry& geo = kGlossGeometries[g];
    const double theta = geo.angle_deg * kRadPerDeg;
    glass_reflectance_[g] = fresnel_unpolarised(std::cos(theta), kBlackGlassIndex);
    const double su = geo.source_in_plane_deg * kRadPerDeg, sv = geo.source_perpendicular_deg * kRadPerDeg;
    const double ru = geo.receptor_in_plane_deg * kRadPerDeg, rv = geo.receptor_perpendicular_deg * kRadPerDeg;
    const double dsu = su / kSourcePoints, dsv = sv / kSourcePoints;
    const double dru = ru / kReceptorPoints, drv = rv / kReceptorPoints;
    double incident = 0;  // int_S cos(theta_l) dl
    std::vector<GlossTerm> terms;
    int source = 0;
    for (int i = 0; i < kSourcePoints; ++i)
      for (int j = 0; j < kSourcePoints; ++j, ++source) {
        const double u = -su / 2 + (i + 0.5) * dsu, v = -sv / 2 + (j + 0.5) * dsv;
        const Eigen::Vector3d l = aperture_direction(theta, u, v, +1);
        const double dl = std::cos(v) * dsu * dsv;
        incident += l.z() * dl;
        for (int a = 0; a < kReceptorPoints; ++a)
          for (int b = 0; b < kReceptorPoints; ++b) {
            const double ur = -ru / 2 + (a + 0.5) * dru, vr = -rv / 2 + (b + 0.5) * drv;
            const Eigen::Vector3d o = aperture_direction(theta, ur, vr, -1);
            const double dv = std::cos(vr) * dru * drv;
            terms.push_back({directions_.size(), source, l.z() * o.z() * dl * dv});
            directions_.push_back(from_light_view(l, o).hd);
          }
      }
    for (GlossTerm& t : terms) t.weight /= incident;
    gloss_[g] = std::move(terms);
  }
}

Figures Design::figures(std::span<const Rgb> f_r) const {
  Figures out;
  for (std::size_t a = 0; a < kAspecularDeg.size(); ++a) {
    Rgb r;
    for (int c = 0; c < 3; ++c) r[c] = std::numbers::pi * f_r[a][c];
    out.lab[a] = lab_of_xyz(xyz_of_reflectance_factor(r));
  }
  constexpr int kSources = kSourcePoints * kSourcePoints;
  for (std::size_t g = 0; g < gloss_.size(); ++g) {
    // Per source point: the receptor integral over cells with data, scaled up by the share they hold.
    std::array<double, kSources> sum{}, held{}, all{};
    for (const GlossTerm& t : gloss_[g]) {
      all[t.source] += t.weight;
      const Rgb& f = f_r[t.direction];
      if (!std::isfinite(f[0]) || !std::isfinite(f[1]) || !std::isfinite(f[2])) continue;
      held[t.source] += t.weight;
      sum[t.source] += t.weight * luminous_factor(f);
    }
    double rs = 0;
    for (int s = 0; s < kSources; ++s)
      if (held[s] > 0) rs += sum[s] * all[s] / held[s];
    out.gloss_gu[g] = 100.0 * rs / glass_reflectance_[g];
  }
  return out;
}

Figures figures_of(const Material& m, const Design& d) {
  std::vector<Rgb> f;
  f.reserve(d.directions().size());
  for (const HalfDiff& hd : d.directions()) f.push_back(m.eval(hd));
  return d.figures(f);
}

}  // namespace brdf::qc
