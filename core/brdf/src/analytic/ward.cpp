#include "brdf/analytic/ward.h"

#include <cmath>
#include <limits>
#include <numbers>

namespace brdf::analytic {
namespace {

// Lobe shape at unit rho_s.
double specular_shape(double alpha, const HalfDiff& hd) {
  const CosPair c = normal_cosines(hd);
  if (c.cos_light <= 0 || c.cos_view <= 0) return 0.0;
  const double t = std::tan(hd.theta_h_rad);
  return std::exp(-t * t / (alpha * alpha)) / (4 * std::numbers::pi * alpha * alpha * std::sqrt(c.cos_light * c.cos_view));
}

// min sum w (a x + b y - v)^2 over x, y >= 0.
std::pair<double, double> nnls2(const std::vector<double>& a, const std::vector<double>& b, std::span<const double> v,
                                const std::vector<double>& w) {
  double saa = 0, sbb = 0, sab = 0, sav = 0, sbv = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    saa += w[i] * a[i] * a[i];
    sbb += w[i] * b[i] * b[i];
    sab += w[i] * a[i] * b[i];
    sav += w[i] * a[i] * v[i];
    sbv += w[i] * b[i] * v[i];
  }
  auto cost = [&](double x, double y) {
    double c = 0;
    for (std::size_t i = 0; i < a.size(); ++i) c += w[i] * std::pow(a[i] * x + b[i] * y - v[i], 2);
    return c;
  };
  std::pair<double, double> best{saa > 0 ? std::max(sav / saa, 0.0) : 0.0, 0.0};
  const std::pair<double, double> only_s{0.0, sbb > 0 ? std::max(sbv / sbb, 0.0) : 0.0};
  if (cost(only_s.first, only_s.second) < cost(best.first, best.second)) best = only_s;
  const double det = saa * sbb - sab * sab;
  if (det > 1e-300 * saa * sbb) {
    const double x = (sav * sbb - sbv * sab) / det, y = (sbv * saa - sav * sab) / det;
    if (x >= 0 && y >= 0 && cost(x, y) < cost(best.first, best.second)) best = {x, y};
  }
  return best;
}

}  // namespace

double ward_eval(const WardParams& p, const HalfDiff& hd) {
  const CosPair c = normal_cosines(hd);
  if (c.cos_light <= 0 || c.cos_view <= 0) return 0.0;
  return p.rho_d / std::numbers::pi + p.rho_s * specular_shape(p.alpha, hd);
}

WardParams fit_ward(std::span<const HalfDiff> dirs, std::span<const double> values, double eps) {
  const std::size_t n = dirs.size();
  std::vector<double> a(n, 1.0 / std::numbers::pi), b(n), w(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = 1.0 / std::pow(std::max(values[i], 1e-6), 2);
  WardParams best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int g = 0; g <= 60; ++g) {
    const double alpha = 0.005 * std::pow(200.0, g / 60.0);  // 0.005 .. 1
    for (std::size_t i = 0; i < n; ++i) b[i] = specular_shape(alpha, dirs[i]);
    const auto [rd, rs] = nnls2(a, b, values, w);
    double cost = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double fit = rd * a[i] + rs * b[i];
      cost += std::pow(std::log((fit + eps) / (std::max(values[i], 0.0) + eps)), 2);
    }
    if (cost < best_cost) best_cost = cost, best = {rd, rs, alpha};
  }
  return best;
}

}  // namespace brdf::analytic
