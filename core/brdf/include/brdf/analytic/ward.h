#pragma once
// The isotropic Ward model (Ward 1992, "Measuring and Modeling Anisotropic Reflection", eq. 5a with
// alpha_x = alpha_y), the parametric baseline of the paper's Fig. 8:
//   f = rho_d / pi + rho_s exp(-tan^2 theta_h / alpha^2) / (4 pi alpha^2 sqrt(cos theta_i cos theta_o)).
// Fitted per colour channel to samples: for each alpha on a log grid (0.005 .. 1), f is linear in
// (rho_d, rho_s) >= 0, solved by non-negative least squares on the relative residual (weights
// 1 / max(f_measured, 1e-6)^2, close to a fit of log f); the alpha with the least sum of squared
// log-ratio residuals ln((f_fit + eps) / (f_meas + eps)) wins.
#include <span>
#include <vector>

#include "brdf/material.h"

namespace brdf::analytic {

struct WardParams {
  double rho_d = 0, rho_s = 0, alpha = 0.1;
};

double ward_eval(const WardParams& p, const HalfDiff& hd);

// directions[i] measured values[i] (one channel). Needs at least one sample.
WardParams fit_ward(std::span<const HalfDiff> directions, std::span<const double> values, double eps = 1e-3);

class WardMaterial final : public Material {
 public:
  WardMaterial(std::string name, std::array<WardParams, 3> p) : name_(std::move(name)), p_(p) {}
  const std::string& name() const override { return name_; }
  Rgb eval(const HalfDiff& hd) const override {
    return {ward_eval(p_[0], hd), ward_eval(p_[1], hd), ward_eval(p_[2], hd)};
  }
  const std::array<WardParams, 3>& params() const { return p_; }

 private:
  std::string name_;
  std::array<WardParams, 3> p_;
};

}  // namespace brdf::analytic
