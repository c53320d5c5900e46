#pragma once
// The log-relative mapping of Nielsen et al. 2015, eq. 1:
//   x = ln((rho * cw + eps) / (rho_ref * cw + eps)),   cw = max(cos theta_i cos theta_o, c_min) (eq. 2),
// and its inverse  rho = (exp(x) * (rho_ref * cw + eps) - eps) / cw, clamped at 0 (a reconstruction is
// never "not measured"). rho and rho_ref are f_r in 1/sr; cw is one constant per cell.
#include <algorithm>
#include <cmath>

namespace brdf {

struct MappingParams {
  double eps = 1e-3;      // paper: 0.001
  double cos_clip = 0.01; // c_min of eq. 2, as the reference code
};

// The parameters' bounds (training options and model files): an eps below 1e-9 or above 1000 leaves
// eq. 1 nothing to compare, a clip outside [1e-9, 1] is no cosine.
inline constexpr double kMinMappingEps = 1e-9, kMaxMappingEps = 1e3;
inline constexpr double kMinCosClip = 1e-9;

inline double map_log_relative(double rho, double rho_ref, double cw, double eps) {
  return std::log((rho * cw + eps) / (rho_ref * cw + eps));
}

inline double unmap_log_relative(double x, double rho_ref, double cw, double eps) {
  return std::max((std::exp(x) * (rho_ref * cw + eps) - eps) / cw, 0.0);
}

}  // namespace brdf
