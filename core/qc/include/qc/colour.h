#pragma once
// Colour of a reflectance factor as a colorimeter reports it: CIE XYZ, CIELAB and CIEDE2000.
//
// The models hold linear RGB f_r, not spectra. A reflectance factor R = pi f_r (1 for the perfect
// white diffuser) in linear RGB with the sRGB primaries (IEC 61966-2-1) becomes XYZ through the sRGB
// matrix, whose white (1, 1, 1) is D65 for the 2 deg observer, rescaled per coordinate so that the white
// is D65 for the 10 deg observer (the illuminant/observer of multi-angle colour, ASTM E2194):
//   [X]         [0.4124 0.3576 0.1805] [R]
//   [Y] = 100 S [0.2126 0.7152 0.0722] [G],   S = diag(94.811 / 95.05, 1, 107.304 / 108.90).
//   [Z]         [0.0193 0.1192 0.9505] [B]
// A neutral reflectance therefore has a* = b* = 0, as it does on a spectrophotometer.
#include "brdf/material.h"

namespace brdf::qc {

struct Xyz {
  double X = 0, Y = 0, Z = 0;
};
struct Lab {
  double L = 0, a = 0, b = 0;
};

// CIE D65, 10 deg observer (CIE 15:2004, Table T.3), Y = 100.
inline constexpr Xyz kD65Observer10{94.811, 100.0, 107.304};

// XYZ (white Y = 100) of a linear-RGB reflectance factor.
Xyz xyz_of_reflectance_factor(const Rgb& r);
// Y / 100: the luminous reflectance factor (used by the gloss scale).
double luminous_factor(const Rgb& r);

// CIE 1976 L*a*b* (CIE 15:2004, eq. 8.1-8.3) relative to `white`.
Lab lab_of_xyz(const Xyz& xyz, const Xyz& white = kD65Observer10);

// CIEDE2000 total colour difference with kL = kC = kH = 1 (CIE 142-2001; the implementation notes of
// Sharma, Wu and Dalal 2005, eq. 1-22, including their conventions for hue at zero chroma).
double ciede2000(const Lab& reference, const Lab& sample);

}  // namespace brdf::qc
