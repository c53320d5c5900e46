#include "brdf/merl_grid.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "base/units.h"

namespace brdf::merl {
namespace {

constexpr double kHalfPi = std::numbers::pi / 2.0;
constexpr double kFloorGuard = 1e-9;  // reference-facts.md: robust floor lookups

int robust_floor(double x, int bins) {
  const int b = static_cast<int>(std::floor(x + kFloorGuard));
  return std::clamp(b, 0, bins - 1);
}

}  // namespace

std::size_t linear_index(const Cell& c) {
  assert(c.theta_h >= 0 && c.theta_h < kThetaHBins && c.theta_d >= 0 && c.theta_d < kThetaDBins &&
         c.phi_d >= 0 && c.phi_d < kPhiDBins);
  return static_cast<std::size_t>(c.phi_d) +
         kPhiDBins * (static_cast<std::size_t>(c.theta_d) + kThetaDBins * static_cast<std::size_t>(c.theta_h));
}

Cell cell_of(std::size_t linear) {
  assert(linear < kCells);
  Cell c;
  c.phi_d = static_cast<int>(linear % kPhiDBins);
  linear /= kPhiDBins;
  c.theta_d = static_cast<int>(linear % kThetaDBins);
  c.theta_h = static_cast<int>(linear / kThetaDBins);
  return c;
}

double theta_h_bin_start_rad(int i) {
  const double t = static_cast<double>(i) / kThetaHBins;
  return t * t * kHalfPi;
}
double theta_d_bin_start_rad(int j) { return j * brdf::kRadPerDeg; }
double phi_d_bin_start_rad(int k) { return k * brdf::kRadPerDeg; }

HalfDiff cell_angles(const Cell& c) {
  return {theta_h_bin_start_rad(c.theta_h), theta_d_bin_start_rad(c.theta_d), phi_d_bin_start_rad(c.phi_d)};
}

std::array<double, 3> grid_coordinates(const HalfDiff& hd) {
  const double th = std::clamp(hd.theta_h_rad, 0.0, kHalfPi);
  const double td = std::clamp(hd.theta_d_rad, 0.0, kHalfPi);
  return {std::sqrt(th / kHalfPi) * kThetaHBins, td * brdf::kDegPerRad, fold_phi_d(hd.phi_d_rad) * brdf::kDegPerRad};
}

Cell lookup(const HalfDiff& hd) {
  const auto u = grid_coordinates(hd);
  Cell c{robust_floor(u[0], kThetaHBins), robust_floor(u[1], kThetaDBins), 0};
  // phi_d = 180 deg (after rounding) folds onto cell 0, see header.
  const int k = static_cast<int>(std::floor(u[2] + kFloorGuard));
  c.phi_d = k >= kPhiDBins ? k - kPhiDBins : std::max(k, 0);
  return c;
}

bool horizon_valid(const Cell& c) {
  const CosPair cp = normal_cosines(cell_angles(c));
  return cp.cos_light > 0.0 && cp.cos_view > 0.0;
}

double cos_weight(const Cell& c, double c_min) {
  const CosPair cp = normal_cosines(cell_angles(c));
  return std::max(cp.cos_light * cp.cos_view, c_min);
}

const std::vector<LightView>& cell_light_views() {
  static const std::vector<LightView> views = [] {
    std::vector<LightView> v(kCells);
#pragma omp parallel for schedule(static)
    for (std::size_t l = 0; l < kCells; ++l) v[l] = to_light_view(cell_angles(cell_of(l)));
    return v;
  }();
  return views;
}

const std::vector<std::uint32_t>& horizon_valid_cells() {
  static const std::vector<std::uint32_t> cells = [] {
    std::vector<std::uint32_t> v;
    v.reserve(kHorizonValidCells);
    for (std::size_t l = 0; l < kCells; ++l)
      if (horizon_valid(cell_of(l))) v.push_back(static_cast<std::uint32_t>(l));
    return v;
  }();
  return cells;
}

}  // namespace brdf::merl
