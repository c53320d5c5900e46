#pragma once
// Gaussian priors of the two-lobe family's parameters (two_lobe.h), one per family of materials, fitted
// at development time by tools/fit_priors to measured materials (provenance in fitted_priors.cpp and
// docs/model.md). Only these summary statistics are in the product, no measured value.
#include <array>
#include <span>

#include "brdf/analytic/two_lobe.h"

namespace brdf::analytic {

struct FamilyPrior {
  const char* name;
  int members;    // fitted materials in the family
  double weight;  // members / all fitted
  TwoLobeParams mean;
  std::array<double, kTwoLobeParams * kTwoLobeParams> chol;  // lower Cholesky factor of the covariance, row-major
};

std::span<const FamilyPrior> fitted_priors();

// z = mean + L u, u standard normal: a draw from a family.
TwoLobeParams draw_from_prior(const FamilyPrior& f, std::span<const double, kTwoLobeParams> u);

}  // namespace brdf::analytic
