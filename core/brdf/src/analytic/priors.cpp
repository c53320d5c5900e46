#include "brdf/analytic/priors.h"

namespace brdf::analytic {

TwoLobeParams draw_from_prior(const FamilyPrior& f, std::span<const double, kTwoLobeParams> u) {
  TwoLobeParams z = f.mean;
  for (int r = 0; r < kTwoLobeParams; ++r)
    for (int q = 0; q <= r; ++q) z[static_cast<std::size_t>(r)] += f.chol[chol_index(r, q)] * u[static_cast<std::size_t>(q)];
  return z;
}

}  // namespace brdf::analytic
