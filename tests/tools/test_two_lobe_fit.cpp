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
  // A metal-like member: no diffuse part (its colour on the lower bound), a sharp and a broad lobe, a
  // shape that widens the peak's skirt and darkens it towards grazing theta_d (the fit starts flat).
  namespace zi = a::two_lobe_z;
  a::TwoLobeParams z{};
  for (int c = 0; c < 3; ++c) {
    z[zi::diffuse(c)] = a::kLnColourMin;
    z[zi::lobe_colour(0, c)] = 0.5 - 0.3 * c;
    z[zi::lobe_colour(1, c)] = -3.0 - 0.25 * c;
  }
  z[zi::lobe_gain(0)] = 0.0, z[zi::lobe_alpha(0)] = -3.0, z[zi::lobe_gamma(0)] = -3.5, z[zi::cos_power(0)] = 1.0;
  z[zi::lobe_gain(1)] = 2.0, z[zi::lobe_alpha(1)] = -0.5, z[zi::lobe_gamma(1)] = -2.0, z[zi::cos_power(1)] = 2.0;
  z[zi::edge()] = 0.0;
  z[zi::shape_half(3)] = 0.8, z[zi::shape_half(4)] = 0.5, z[zi::shape_diff(2)] = -0.7, z[zi::shape_diff(3)] = -1.2;
  z[zi::width_grazing(0)] = 0.5;  // the sharp lobe widens towards grazing theta_d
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
