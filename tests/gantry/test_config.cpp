#include <catch2/catch.hpp>

#include "sim_config.h"

using Catch::Matchers::Contains;

TEST_CASE("config/sim.json parses into a complete gantry", "[gantry][config]") {
  const auto g = gantry::parse_gantry_config(test::sim_json(), "sim.json");
  CHECK(g.axes.size() == 5);
  CHECK(g.geometry.type == "two_arm_spherical");
  CHECK(g.axis("tile_slide").kind == gantry::AxisKind::linear);
  CHECK(g.camera.sensor == gantry::SensorKind::bayer_rggb);
  CHECK(g.hash.size() == 16);
  // The same document gives the same hash; any change gives another.
  auto j = test::sim_json();
  CHECK(gantry::parse_gantry_config(j, "x").hash == g.hash);
  j["camera"]["bits"] = 16;
  CHECK(gantry::parse_gantry_config(j, "x").hash != g.hash);
}

TEST_CASE("config errors name the JSON pointer, the value and the bound", "[gantry][config]") {
  auto j = test::sim_json();
  j["axes"][2]["max_velocity"] = -3;
  CHECK_THAT(test::config_error(j), Contains("/axes/2/max_velocity = -3: must lie within [0.001, 100000]"));

  j = test::sim_json();
  j["constraints"]["max_zenith_deg"] = 95;
  CHECK_THAT(test::config_error(j), Contains("/constraints/max_zenith_deg = 95: must be at most 90"));

  j = test::sim_json();
  j["axes"][0]["limits"] = {-3.5, 3.5};
  j["axes"][0]["home"]["position"] = 0;
  CHECK(test::config_error(j).empty());  // legal but suspicious limits still parse...
  j["axes"][0]["limits"] = {-800, 800};
  CHECK_THAT(test::config_error(j), Contains("/axes/0/limits"));  // ... beyond two turns do not

  j = test::sim_json();
  j["geometry"]["type"] = "delta";
  CHECK_THAT(test::config_error(j), Contains("/geometry/type = \"delta\": unknown geometry (known: two_arm_spherical"));

  j = test::sim_json();
  j["geometry"]["axes"]["camera_azimuth"] = "nope";
  CHECK_THAT(test::config_error(j), Contains("/geometry/axes/camera_azimuth = \"nope\": names no axis"));

  j = test::sim_json();
  j["geometry"]["axes"]["camera_azimuth"] = "tile_slide";
  CHECK_THAT(test::config_error(j), Contains("must name a rotary axis"));

  j = test::sim_json();
  j["camera"]["bits"] = 10;
  CHECK_THAT(test::config_error(j), Contains("/camera/bits = 10: must be 8, 12 or 16"));

  j = test::sim_json();
  j["camera"]["exposur_us"] = 5;
  CHECK_THAT(test::config_error(j), Contains("/camera/exposur_us: unknown key"));

  j = test::sim_json();
  j["light"].erase("distance_mm");
  CHECK_THAT(test::config_error(j), Contains("/light/distance_mm: missing"));

  j = test::sim_json();
  j["white_tile"]["in_position"] = 500;
  CHECK_THAT(test::config_error(j), Contains("/white_tile/in_position = 500: must lie within the limits of axis tile_slide"));

  j = test::sim_json();
  j["measurement"]["initial_exposure_us"] = 1;
  CHECK_THAT(test::config_error(j), Contains("/measurement/initial_exposure_us = 1: must be at least 20"));

  j = test::sim_json();
  j["axes"][1]["home"]["position"] = 100;
  CHECK_THAT(test::config_error(j), Contains("/axes/1/home/position = 100: must lie within the axis limits"));
}

TEST_CASE("physical bounds, not \"above 0\": denormal speeds, overflowing integers, endless exposures", "[gantry][config]") {
  auto j = test::sim_json();
  j["axes"][0]["acceleration"] = 5e-324;
  CHECK_THAT(test::config_error(j), Contains("/axes/0/acceleration = 5e-324: must lie within [0.001, 1e+07]"));
  j = test::sim_json();
  j["axes"][1]["max_velocity"] = 5e-324;
  CHECK_THAT(test::config_error(j), Contains("/axes/1/max_velocity = 5e-324: must lie within [0.001, 100000]"));
  j = test::sim_json();
  j["camera"]["min_roi_pixels"] = 1e10;  // was cast to an int: the constraint switched off
  CHECK_THAT(test::config_error(j), Contains("/camera/min_roi_pixels = 10000000000.0: must lie within [1, 1310720]"));
  j = test::sim_json();
  j["camera"]["min_roi_pixels"] = 300.5;
  CHECK_THAT(test::config_error(j), Contains("/camera/min_roi_pixels = 300.5: must be a whole number"));
  j = test::sim_json();
  j["measurement"]["planning_exposure_s"] = 1e308;  // wrote null times into PLAN.json
  CHECK_THAT(test::config_error(j), Contains("/measurement/planning_exposure_s = 1e+308: must lie within [0, 600]"));
  j = test::sim_json();
  j["camera"]["width_px"] = 1280.5;
  CHECK_THAT(test::config_error(j), Contains("/camera/width_px = 1280.5: must be a whole number"));
}

TEST_CASE("a footprint that cannot hold the region of interest is a config error", "[gantry][config]") {
  auto j = test::sim_json();
  j["camera"]["min_roi_pixels"] = 1e6;
  const auto g = gantry::parse_gantry_config(j, "t.json");
  const gantry::Kinematics k(g);
  CHECK_THROWS_WITH(gantry::Constraints(k), Contains("/camera/min_roi_pixels"));
  j = test::sim_json();
  j["light"]["beam_half_angle_deg"] = 0.01;
  const auto g2 = gantry::parse_gantry_config(j, "t.json");
  const gantry::Kinematics k2(g2);
  CHECK_THROWS_WITH(gantry::Constraints(k2), Contains("/light/beam_half_angle_deg"));
}

TEST_CASE("the white tile's tabulated BRDF interpolates in the view zenith", "[gantry][config]") {
  const auto g = gantry::parse_gantry_config(test::sim_json(), "sim.json");
  const double pi = 3.14159265358979323846;
  CHECK(g.tile.brdf(0, 0.0) == Approx(0.98 / pi));
  CHECK(g.tile.brdf(0, 67.5 * pi / 180) == Approx(0.98 / pi * 0.935));
  CHECK(g.tile.brdf(1, 89 * pi / 180) == Approx(0.98 / pi * 0.8));
}
