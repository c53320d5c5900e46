#pragma once
// What a multi-angle spectrophotometer and a gloss meter would report for a material, predicted from
// its f_r (qc/geometry.h for the geometries, qc/colour.h for the colour pipeline).
//
// Colour at aspecular angle a: the reflectance factor R = pi f_r(l, v_a) -> CIELAB (point geometry;
// the instruments' apertures are a few degrees and the colour varies slowly away from the mirror).
// Gloss at angle g, with source image S and receptor field V (rectangles, qc/geometry.h): the specular
// reflectance is the flux through V over the flux incident from S,
//   R_s = int_S int_V f_r(l, v) cos(theta_l) cos(theta_v) dv dl / int_S cos(theta_l) dl
// (a mirror of reflectance F gives R_s = F when V holds the mirror image of S), luminous (Y-weighted),
// and the gloss is G = 100 R_s / F_1.567(g) gloss units. Both integrals use the midpoint rule on
// kSourcePoints x kSourcePoints and kReceptorPoints x kReceptorPoints cells.
#include <array>
#include <span>
#include <vector>

#include "brdf/material.h"
#include "brdf/rusinkiewicz.h"
#include "qc/colour.h"

namespace brdf::qc {

struct Figures {
  std::array<Lab, 6> lab{};                 // at kAspecularDeg
  std::array<double, 3> gloss_gu{};         // at kGlossGeometries
};

// The directions every material is evaluated at, and how their values make the figures.
class Design {
 public:
  static constexpr int kSourcePoints = 5, kReceptorPoints = 9;
  Design();

  // Colour directions first (one per aspecular angle), then each gloss geometry's pairs.
  const std::vector<HalfDiff>& directions() const { return directions_; }
  // f_r at directions(); a direction whose value is not finite (no data there) is left out of its
  // aperture integral, which is then taken over the receptor cells that have data.
  Figures figures(std::span<const Rgb> f_r) const;

 private:
  struct GlossTerm {
    std::size_t direction;
    int source;
    double weight;  // cos(theta_l) cos(theta_v) dl dv / int_S cos(theta_l) dl
  };
  std::vector<HalfDiff> directions_;
  std::array<std::vector<GlossTerm>, 3> gloss_;
  std::array<double, 3> glass_reflectance_{};
};

// The figures of a material, evaluated at the design's directions.
Figures figures_of(const Material& m, const Design& d);

}  // namespace brdf::qc
