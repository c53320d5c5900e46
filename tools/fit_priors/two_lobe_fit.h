#pragma once
// Development-time fit of one measured material to the two-lobe family (brdf/analytic/two_lobe.h):
// Levenberg-Marquardt on the unconstrained parameters, minimising the mapped (log-relative, eq. 1)
// squared error over a fixed random subset of the MERL grid's horizon-valid cells, which is the same
// error `brdf eval` reports (the reference of eq. 1 cancels in a difference).
#include <cstdint>
#include <vector>

#include "brdf/analytic/two_lobe.h"
#include "brdf/material.h"

namespace fit_priors {

// The cells a fit uses: wi, wo, cosine weight (eq. 2) per cell.
struct FitCells {
  std::vector<std::uint32_t> index;
  std::vector<Eigen::Vector3d> wi, wo;
  std::vector<double> cw;
};
FitCells sample_cells(int count, std::uint64_t seed, double cos_clip);

struct FitResult {
  brdf::analytic::TwoLobeParams z{};
  double rmse = 0;  // mapped RMSE over the cells, mean over channels
};

// The best of several starts. `material` must be prepared (Material::prepare).
FitResult fit_two_lobe(const brdf::Material& material, const FitCells& cells, double eps);

// Mapped RMSE (mean over channels) of the fitted family against the material over `cells`.
double mapped_rmse(const brdf::Material& material, const brdf::analytic::TwoLobeParams& z, const FitCells& cells,
                   double eps);

}  // namespace fit_priors
