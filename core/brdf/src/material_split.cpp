#include "brdf/material_split.h"

#include <algorithm>
#include <numbers>

#include "base/units.h"

namespace brdf {

SoftSpecularRule SoftSpecularRule::paper_default() {
  constexpr double deg = kRadPerDeg;
  SoftSpecularRule r;
  r.in_peak = {0.0, 20.0 * deg, 90.0 * deg};
  r.out_of_peak = {45.0 * deg, 20.0 * deg, 90.0 * deg};
  return r;
}

double SoftSpecularRule::ratio(const Rgb& in, const Rgb& out) const {
  const double a = (in[0] + in[1] + in[2]) / 3.0, b = (out[0] + out[1] + out[2]) / 3.0;
  return std::max(a, 0.0) / std::max(b, 1e-12);
}

double SoftSpecularRule::ratio(const Material& m) const { return ratio(m.eval(in_peak), m.eval(out_of_peak)); }

}  // namespace brdf
