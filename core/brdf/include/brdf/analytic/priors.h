#pragma once
// Gaussian priors of the two-lobe family's parameters (two_lobe.h), one per family of materials, fitted
// at development time by tools/fit_priors to measured materials (provenance in fitted_priors.cpp and
// docs/model.md). Only these summary statistics are in the product, no measured value.
#include <array>
#include <cstddef>
#include <span>

#include "brdf/analytic/two_lobe.h"

namespace brdf::analytic {

// The lower triangle of a kTwoLobeParams-square matrix, row by row: L(r, q), q <= r, at r (r + 1) / 2 + q.
inline constexpr int kCholEntries = kTwoLobeParams * (kTwoLobeParams + 1) / 2;
constexpr std::size_t chol_index(int r, int q) { return static_cast<std::size_t>(r * (r + 1) / 2 + q); }

struct FamilyPrior {
  const char* name;
  int members;    // fitted materials in the family
  double weight;  // members / all fitted
  TwoLobeParams mean;
  std::array<double, kCholEntries> chol;  // lower Cholesky factor L of the covariance, packed by rows (chol_index)
};

std::span<const FamilyPrior> fitted_priors();

// z = mean + L u, u standard normal: a draw from a family.
TwoLobeParams draw_from_prior(const FamilyPrior& f, std::span<const double, kTwoLobeParams> u);

}  // namespace brdf::analytic
