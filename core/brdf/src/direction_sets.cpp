#include "brdf/direction_sets.h"

#include <array>
#include <cmath>
#include <numbers>

#include "base/units.h"
#include "brdf/instrument_geometry.h"

namespace brdf {
namespace {


std::vector<HalfDiff> from_degrees(std::initializer_list<std::array<double, 3>> v) {
  std::vector<HalfDiff> out;
  for (const auto& d : v) out.push_back({d[0] * brdf::kRadPerDeg, d[1] * brdf::kRadPerDeg, d[2] * brdf::kRadPerDeg});
  return out;
}

}  // namespace

std::vector<HalfDiff> table1_directions(int n) {
  switch (n) {
    case 1: return from_degrees({{0, 66, 0}});
    case 2: return from_degrees({{2, 40, 24}, {29, 21, 52}});
    case 5: return from_degrees({{1, 4, 36}, {77, 13, 86}, {8, 79, 85}, {3, 74, 145}, {13, 52, 80}});
    case 10:
      return from_degrees({{3, 12, 28}, {63, 19, 89}, {5, 77, 77}, {2, 60, 180}, {15, 4, 130}, {1, 6, 37},
                           {2, 79, 110}, {39, 76, 89}, {0, 71, 104}, {5, 75, 180}});
    case 20:
      return from_degrees({{9, 12, 69},  {66, 35, 103}, {4, 76, 150}, {3, 79, 107}, {33, 63, 105},
                           {1, 7, 174},  {21, 8, 180},  {7, 64, 180}, {6, 73, 180}, {2, 63, 95},
                           {11, 11, 124}, {6, 74, 123}, {1, 62, 129}, {33, 49, 24}, {14, 71, 55},
                           {8, 35, 180}, {31, 77, 91},  {2, 72, 130}, {2, 47, 113}, {10, 43, 68}});
    default: return {};
  }
}

std::vector<double> table2_theta_d_rad(int n) {
  switch (n) {
    case 1: return {5 * brdf::kRadPerDeg};
    case 2: return {4 * brdf::kRadPerDeg, 70 * brdf::kRadPerDeg};
    case 5: return {4 * brdf::kRadPerDeg, 10 * brdf::kRadPerDeg, 31 * brdf::kRadPerDeg, 68 * brdf::kRadPerDeg, 75 * brdf::kRadPerDeg};
    default: return {};
  }
}

std::vector<HalfDiff> industry_directions() {
  const double illumination = qc::kColourIlluminationDeg * kRadPerDeg;
  std::vector<HalfDiff> out;
  for (double aspecular_deg : {15.0, 25.0, 45.0, 75.0, 110.0})
    out.push_back(from_light_view(qc::colour_light(illumination), qc::aspecular_view(illumination, aspecular_deg * kRadPerDeg)).hd);
  return out;
}

}  // namespace brdf
