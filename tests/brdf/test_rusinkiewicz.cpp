#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "base/units.h"
#include "base/rng.h"
#include "brdf/rusinkiewicz.h"
#include "shared_data.h"

using brdf::HalfDiff;
using Eigen::Vector3d;

TEST_CASE("Rusinkiewicz angles match the independent check values", "[rusinkiewicz]") {
  const auto doc = test::read_json(test::shared_data() / "check-geometry.json");
  for (const auto& d : doc.at("directions")) {
    const HalfDiff hd{d.at("theta_h_deg").get<double>() * brdf::kRadPerDeg, d.at("theta_d_deg").get<double>() * brdf::kRadPerDeg,
                      d.at("phi_d_deg").get<double>() * brdf::kRadPerDeg};
    const double phi_h = d.at("phi_h_deg").get<double>() * brdf::kRadPerDeg;
    const auto lv = brdf::to_light_view(hd, phi_h);
    const Vector3d wi(d["w_i"][0], d["w_i"][1], d["w_i"][2]), wo(d["w_o"][0], d["w_o"][1], d["w_o"][2]);
    CAPTURE(d.dump());
    CHECK((lv.light - wi).norm() < 1e-9);
    CHECK((lv.view - wo).norm() < 1e-9);
    const auto back = brdf::from_light_view(wi, wo);
    CHECK(back.hd.theta_h_rad == Approx(hd.theta_h_rad).margin(1e-9));
    CHECK(back.hd.theta_d_rad == Approx(hd.theta_d_rad).margin(1e-9));
    if (hd.theta_h_rad > 0) {  // at theta_h = 0, phi_h is taken as 0 and phi_d absorbs it
      CHECK(std::remainder(back.hd.phi_d_rad - hd.phi_d_rad, 2 * std::numbers::pi) == Approx(0).margin(1e-9));
      CHECK(std::remainder(back.phi_h_rad - phi_h, 2 * std::numbers::pi) == Approx(0).margin(1e-9));
    }
  }
}

TEST_CASE("Round trips over the hemisphere in both directions", "[rusinkiewicz]") {
  brdf::Rng rng(7);
  int checked = 0;
  for (int n = 0; n < 20000; ++n) {
    const HalfDiff hd{rng.uniform(1e-4, std::numbers::pi / 2), rng.uniform(1e-4, std::numbers::pi / 2),
                      rng.uniform(0, 2 * std::numbers::pi)};
    const double phi_h = rng.uniform(-std::numbers::pi + 1e-6, std::numbers::pi);
    const auto lv = brdf::to_light_view(hd, phi_h);
    REQUIRE(lv.light.norm() == Approx(1.0).epsilon(1e-12));
    REQUIRE(lv.view.norm() == Approx(1.0).epsilon(1e-12));
    const auto back = brdf::from_light_view(lv.light, lv.view);
    REQUIRE(back.hd.theta_h_rad == Approx(hd.theta_h_rad).margin(1e-7));
    REQUIRE(back.hd.theta_d_rad == Approx(hd.theta_d_rad).margin(1e-7));
    REQUIRE(std::remainder(back.hd.phi_d_rad - hd.phi_d_rad, 2 * std::numbers::pi) == Approx(0).margin(1e-7));
    REQUIRE(std::remainder(back.phi_h_rad - phi_h, 2 * std::numbers::pi) == Approx(0).margin(1e-7));
    // and vectors -> angles -> vectors
    const auto again = brdf::to_light_view(back.hd, back.phi_h_rad);
    REQUIRE((again.light - lv.light).norm() < 1e-9);
    REQUIRE((again.view - lv.view).norm() < 1e-9);
    ++checked;
  }
  CHECK(checked == 20000);
}

TEST_CASE("Light and view above the horizon agree with normal_cosines", "[rusinkiewicz]") {
  brdf::Rng rng(3);
  for (int n = 0; n < 2000; ++n) {
    const HalfDiff hd{rng.uniform(0, std::numbers::pi / 2), rng.uniform(0, std::numbers::pi / 2),
                      rng.uniform(0, 2 * std::numbers::pi)};
    const auto lv = brdf::to_light_view(hd);
    const auto c = brdf::normal_cosines(hd);
    REQUIRE(c.cos_light == Approx(lv.light.z()).margin(1e-12));
    REQUIRE(c.cos_view == Approx(lv.view.z()).margin(1e-12));
  }
}

TEST_CASE("Singular cases are resolved as documented", "[rusinkiewicz]") {
  SECTION("theta_h = 0: phi_h = 0") {
    const Vector3d wi(std::sin(0.5), 0.3, std::cos(0.5)), wo(-wi.x(), -wi.y(), wi.z());
    const auto r = brdf::from_light_view(wi, wo);
    CHECK(r.hd.theta_h_rad == Approx(0).margin(1e-12));
    CHECK(r.phi_h_rad == 0.0);
    const auto lv = brdf::to_light_view(r.hd, r.phi_h_rad);
    CHECK((lv.light - wi.normalized()).norm() < 1e-12);
  }
  SECTION("theta_d = 0: phi_d = 0, light = view = half vector") {
    const Vector3d w = Vector3d(0.2, 0.1, 0.9).normalized();
    const auto r = brdf::from_light_view(w, w);
    CHECK(r.hd.theta_d_rad == Approx(0).margin(1e-7));
    CHECK(r.hd.phi_d_rad == 0.0);
    const auto lv = brdf::to_light_view(r.hd, r.phi_h_rad);
    CHECK((lv.light - w).norm() < 1e-7);
  }
  SECTION("light = -view at the horizon: theta_d = 90 deg, finite") {
    const auto r = brdf::from_light_view(Vector3d(1, 0, 0), Vector3d(-1, 0, 0));
    CHECK(r.hd.theta_d_rad == Approx(std::numbers::pi / 2).margin(1e-12));
    CHECK(std::isfinite(r.hd.phi_d_rad));
    CHECK(std::isfinite(r.hd.theta_h_rad));
  }
}

TEST_CASE("Reciprocity: swapping light and view adds 180 deg to phi_d", "[rusinkiewicz]") {
  brdf::Rng rng(11);
  for (int n = 0; n < 2000; ++n) {
    const HalfDiff hd{rng.uniform(0.01, 1.5), rng.uniform(0.01, 1.5), rng.uniform(0, 2 * std::numbers::pi)};
    const auto lv = brdf::to_light_view(hd, rng.uniform(-3, 3));
    const auto a = brdf::from_light_view(lv.light, lv.view);
    const auto b = brdf::from_light_view(lv.view, lv.light);
    REQUIRE(b.hd.theta_h_rad == Approx(a.hd.theta_h_rad).margin(1e-9));
    REQUIRE(b.hd.theta_d_rad == Approx(a.hd.theta_d_rad).margin(1e-9));
    REQUIRE(std::remainder(b.hd.phi_d_rad - a.hd.phi_d_rad - std::numbers::pi, 2 * std::numbers::pi) ==
            Approx(0).margin(1e-9));
    REQUIRE(brdf::fold_phi_d(a.hd.phi_d_rad) == Approx(brdf::fold_phi_d(b.hd.phi_d_rad)).margin(1e-9));
  }
  CHECK(brdf::fold_phi_d(std::numbers::pi) == 0.0);
  CHECK(brdf::fold_phi_d(-0.25) == Approx(std::numbers::pi - 0.25));
}
