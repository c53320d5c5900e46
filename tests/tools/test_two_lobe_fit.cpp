// fit-priors' fit of one material to the two-lobe family (tools/fit_priors/two_lobe_fit.h).
#include <catch2/catch.hpp>

#include "two_lobe_fit.h"

namespace {
namespace a = brdf::analytic;

void require_in_box(const a::TwoLobeParams& z) {
  for (int k = 0; k < a::kTwoLobeParams; ++k) {
    CAPTURE(k, z[static_cast<std::size_t>(k)]);
    REQUIRE(z[static_cast<std::size_t>(k)] >= a::two_lobe_param_range(k).lo);
    REQUIRE(z[static_cast<std::size_t>(k)] <= a::two_lobe_param_range(k).hi);
  }
}

const fit_priors::FitCells& cells() {
  static const fit_priors::FitCells c = fit_priors::sample_cells(1000, 3, 0.01);
  return c;
}
const fit_priors::FitCells& check_cells() {
  static const fit_priors::FitCells c = fit_priors::sample_cells(4000, 4, 0.01);
  return c;
}

}  // namespace

TEST_CASE("A two-lobe fit recovers a member of its family, inside the parameter box", "[fit_priors]") {
  // A metal-like member: no diffuse part (its colour on the lower bound), a sharp and a broad lobe.
  a::TwoLobeParams z{};
  z[0] = z[1] = z[2] = a::kLnColourMin;
  z[3] = 0.5, z[4] = 0.2, z[5] = -0.1, z[6] = 0.0, z[7] = -3.0, z[8] = -3.5;
  z[9] = -3.0, z[10] = -3.2, z[11] = -3.5, z[12] = 2.0, z[13] = -0.5, z[14] = -2.0;
  z[15] = 0.0, z[16] = 1.0, z[17] = 2.0;
  const a::AnalyticMaterial m = a::two_lobe_material("member", z);
  m.prepare();
  const fit_priors::FitResult f = fit_priors::fit_two_lobe(m, cells(), 1e-3);
  require_in_box(f.z);
  CHECK(f.rmse < 0.02);
  CHECK(fit_priors::mapped_rmse(m, f.z, check_cells(), 1e-3) < 0.03);
}

TEST_CASE("Parameters that do not change f stay inside the box (a Lambertian has no lobes)", "[fit_priors]") {
  // Without lobes every lobe parameter is flat once the lobe colours reach their bound: an unbounded fit
  // drifts there to arbitrary values, which would enter the families' covariances.
  const a::AnalyticMaterial m("lambertian", {a::Lambertian{{0.5, 0.3, 0.1}}});
  m.prepare();
  const fit_priors::FitResult f = fit_priors::fit_two_lobe(m, cells(), 1e-3);
  require_in_box(f.z);
  CHECK(f.rmse < 0.02);
}
