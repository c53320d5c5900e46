#include "qc/colour.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "base/units.h"

namespace brdf::qc {

namespace {

constexpr double kSx = 94.811 / 95.05, kSz = 107.304 / 108.90;

// CIE 15:2004 eq. 8.3: f(t) = t^(1/3) above (6/29)^3, else t / (3 (6/29)^2) + 4/29.
double lab_f(double t) {
  constexpr double d = 6.0 / 29.0;
  return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0 / 29.0;
}

// Hue angle in degrees, [0, 360); 0 when a = b = 0 (Sharma et al., eq. 7).
double hue_deg(double b, double a) {
  if (a == 0 && b == 0) return 0;
  double h = std::atan2(b, a) * kDegPerRad;
  return h < 0 ? h + 360 : h;
}

}  // namespace

Xyz xyz_of_reflectance_factor(const Rgb& r) {
  return {100 * kSx * (0.4124 * r[0] + 0.3576 * r[1] + 0.1805 * r[2]),
          100 * (0.2126 * r[0] + 0.7152 * r[1] + 0.0722 * r[2]),
          100 * kSz * (0.0193 * r[0] + 0.1192 * r[1] + 0.9505 * r[2])};
}

double luminous_factor(const Rgb& r) { return 0.2126 * r[0] + 0.7152 * r[1] + 0.0722 * r[2]; }

Lab lab_of_xyz(const Xyz& xyz, const Xyz& white) {
  const double fx = lab_f(xyz.X / white.X), fy = lab_f(xyz.Y / white.Y), fz = lab_f(xyz.Z / white.Z);
  return {116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)};
}

double ciede2000(const Lab& c1, const Lab& c2) {
  using std::cos, std::sin, std::sqrt, std::pow, std::exp, std::abs;
  const double r = kRadPerDeg;
  // Eq. 2-5: a' stretched by G from the mean chroma.
  const double cab = (sqrt(c1.a * c1.a + c1.b * c1.b) + sqrt(c2.a * c2.a + c2.b * c2.b)) / 2;
  const double cab7 = pow(cab, 7);
  const double g = 0.5 * (1 - sqrt(cab7 / (cab7 + pow(25.0, 7))));
  const double a1 = (1 + g) * c1.a, a2 = (1 + g) * c2.a;
  const double cp1 = sqrt(a1 * a1 + c1.b * c1.b), cp2 = sqrt(a2 * a2 + c2.b * c2.b);
  const double h1 = hue_deg(c1.b, a1), h2 = hue_deg(c2.b, a2);
  // Eq. 8-10: differences; dh' is 0 when either chroma is 0.
  const double dl = c2.L - c1.L, dc = cp2 - cp1;
  double dh = 0;
  if (cp1 * cp2 != 0) {
    dh = h2 - h1;
    if (dh > 180) dh -= 360;
    else if (dh < -180) dh += 360;
  }
  const double dH = 2 * sqrt(cp1 * cp2) * sin(dh / 2 * r);
  // Eq. 12-14: means; the mean hue is h1 + h2 when either chroma is 0.
  const double lm = (c1.L + c2.L) / 2, cm = (cp1 + cp2) / 2;
  double hm = h1 + h2;
  if (cp1 * cp2 != 0) {
    if (abs(h1 - h2) <= 180) hm = (h1 + h2) / 2;
    else hm = h1 + h2 < 360 ? (h1 + h2 + 360) / 2 : (h1 + h2 - 360) / 2;
  }
  // Eq. 15-22.
  const double t = 1 - 0.17 * cos((hm - 30) * r) + 0.24 * cos(2 * hm * r) + 0.32 * cos((3 * hm + 6) * r) -
                   0.20 * cos((4 * hm - 63) * r);
  const double dtheta = 30 * exp(-pow((hm - 275) / 25, 2));
  const double cm7 = pow(cm, 7);
  const double rc = 2 * sqrt(cm7 / (cm7 + pow(25.0, 7)));
  const double lm50 = (lm - 50) * (lm - 50);
  const double sl = 1 + 0.015 * lm50 / sqrt(20 + lm50), sc = 1 + 0.045 * cm, sh = 1 + 0.015 * cm * t;
  const double rt = -sin(2 * dtheta * r) * rc;
  const double x = dl / sl, y = dc / sc, z = dH / sh;
  return sqrt(std::max(0.0, x * x + y * y + z * z + rt * y * z));
}

}  // namespace brdf::qc
