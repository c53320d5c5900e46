#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "base/rng.h"
#include "brdf/direction_sets.h"
#include "brdf/merl_grid.h"
#include "gantry/motion.h"
#include "gantry/reachability.h"
#include "sim_config.h"

namespace {
}

TEST_CASE("Table 1, n = 20, on the default sim gantry: all reachable, planned order >= 30 % faster", "[gantry][planner]") {
  const test::Rig rig(test::sim_json());
  const auto dirs = brdf::table1_directions(20);
  const auto plan = rig.planner->plan(dirs, rig.kin->home());
  REQUIRE(plan.unreachable.empty());
  REQUIRE(plan.poses.size() == 20);
  CHECK(plan.planned_time_s <= 0.7 * plan.table_order_time_s);
  std::set<int> seen;
  double sum = 0;
  auto prev = rig.kin->home();
  for (const auto& p : plan.poses) {
    seen.insert(p.index);
    CHECK(rig.constraints->check_axes(p.pose.axes));
    // The pose's forward kinematics is the direction (isotropy and reciprocity folded).
    const auto a = rig.kin->forward(p.pose.axes);
    const auto hd = brdf::from_light_view(a.light, a.camera).hd;
    CHECK(hd.theta_h_rad == Approx(p.direction.theta_h_rad).margin(1e-6));
    CHECK(hd.theta_d_rad == Approx(p.direction.theta_d_rad).margin(1e-6));
    CHECK(std::abs(std::remainder(hd.phi_d_rad - p.direction.phi_d_rad, std::numbers::pi)) < 1e-6);
    CHECK(p.move_time_s == Approx(gantry::move_time_s(rig.config, prev, p.pose.axes)));
    sum += p.move_time_s;
    prev = p.pose.axes;
  }
  CHECK(seen.size() == 20);
  sum += gantry::move_time_s(rig.config, prev, rig.kin->home()) + 20 * rig.config.measurement.planning_exposure_s;
  CHECK(plan.planned_time_s == Approx(sum));
}

TEST_CASE("the exact tour cost never exceeds the table order with the same candidates", "[gantry][planner]") {
  const test::Rig rig(test::sim_json());
  const auto dirs = brdf::table1_directions(10);
  std::vector<std::vector<gantry::PoseCandidate>> layers;
  for (const auto& d : dirs) layers.push_back(rig.planner->candidates(d));
  std::vector<int> order(10);
  for (int i = 0; i < 10; ++i) order[i] = i;
  const double table_best_poses = gantry::tour_time_s(rig.config, rig.kin->home(), layers, order, nullptr);
  const auto plan = rig.planner->plan(dirs, rig.kin->home());
  CHECK(plan.planned_time_s - 10 * rig.config.measurement.planning_exposure_s <= table_best_poses + 1e-9);
}

TEST_CASE("every Table 1 set is reachable on the default gantry", "[gantry][planner]") {
  const test::Rig rig(test::sim_json());
  for (int n : {1, 2, 5, 10, 20}) {
    const auto plan = rig.planner->plan(brdf::table1_directions(n), rig.kin->home());
    CHECK(plan.unreachable.empty());
    CHECK(plan.poses.size() == static_cast<std::size_t>(n));
  }
  // theta_h = 0 (n = 1 and 10) is planned but flagged as finer than the angular resolution.
  const auto plan = rig.planner->plan(brdf::table1_directions(10), rig.kin->home());
  REQUIRE(plan.unresolved.size() == 1);
  CHECK(plan.unresolved[0].index == 8);
}

TEST_CASE("a wider light-camera separation makes Table 1's smallest theta_d unreachable, with the reason", "[gantry][planner]") {
  auto j = test::sim_json();
  j["constraints"]["min_separation_deg"] = 13;
  const test::Rig rig(j);
  const auto dirs = brdf::table1_directions(10);  // theta_d = 4 and 6 deg
  const auto plan = rig.planner->plan(dirs, rig.kin->home());
  REQUIRE(plan.unreachable.size() == 2);
  for (const auto& u : plan.unreachable) {
    CHECK(2 * u.direction.theta_d_rad < 13 * std::numbers::pi / 180);
    CHECK_THAT(u.reason, Catch::Matchers::Contains("below the minimum 13.00 deg"));
  }
  CHECK(plan.poses.size() == 8);
  // The nearest reachable substitute is in the mask and has theta_d >= 6 deg.
  const auto mask = gantry::reachable_mask(*rig.planner);
  const auto cell = gantry::nearest_reachable_cell(mask, plan.unreachable[0].direction);
  REQUIRE(cell);
  CHECK(mask[*cell] == 1);
  CHECK(brdf::merl::cell_of(*cell).theta_d >= 6);
}

TEST_CASE("reachable masks: the default gantry holds Table 1, the in-plane gantry only phi_d = 0", "[gantry][planner]") {
  const test::Rig rig(test::sim_json());
  const auto mask = gantry::reachable_mask(*rig.planner);
  REQUIRE(mask.size() == brdf::merl::kCells);
  for (const auto& d : brdf::table1_directions(20)) CHECK(mask[brdf::merl::linear_index(brdf::merl::lookup(d))] == 1);
  // Cells finer than the angular resolution (theta_h bins 0..5 start below 0.29 deg) are left out.
  CHECK(mask[brdf::merl::linear_index({2, 40, 10})] == 0);
  CHECK(mask[brdf::merl::linear_index({6, 40, 10})] == 1);
  long n = std::count(mask.begin(), mask.end(), 1);
  CHECK(n > 800000);
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) REQUIRE(brdf::merl::horizon_valid(brdf::merl::cell_of(i)));

  auto j = test::sim_json();
  j["geometry"] = {{"type", "in_plane"}, {"axes", {{"light_elevation", "light_el"}, {"camera_elevation", "cam_el"}}}};
  for (int a : {1, 3}) j["axes"][a]["limits"] = {-88, 88};
  const test::Rig plane(j);
  const auto m2 = gantry::reachable_mask(*plane.planner);
  long n2 = 0;
  for (std::size_t i = 0; i < m2.size(); ++i) {
    if (!m2[i]) continue;
    ++n2;
    REQUIRE(brdf::merl::cell_of(i).phi_d == 0);
  }
  CHECK(n2 > 3000);
  // Table 1 directions off the plane are unreachable there.
  const auto plan = plane.planner->plan(brdf::table1_directions(20), plane.kin->home());
  CHECK(!plan.unreachable.empty());
  for (const auto& u : plan.unreachable) CHECK_THAT(u.reason, Catch::Matchers::Contains("no pose of the in_plane geometry"));
}

TEST_CASE("the goniometer plans Table 1 like the two-arm gantry", "[gantry][planner]") {
  auto j = test::sim_json();
  j["geometry"] = {{"type", "goniometer"},
                   {"axes", {{"light_elevation", "light_el"}, {"camera_elevation", "cam_el"}, {"camera_azimuth", "cam_az"}}}};
  j["axes"][1]["limits"] = {-88, 88};
  const test::Rig rig(j);
  const auto plan = rig.planner->plan(brdf::table1_directions(20), rig.kin->home());
  CHECK(plan.unreachable.empty());
  for (const auto& p : plan.poses) {
    CHECK(p.pose.axes[0] == rig.kin->home()[0]);  // light_az is not part of this geometry: never moves
    const auto a = rig.kin->forward(p.pose.axes);
    CHECK(std::abs(a.light.y()) < 1e-9);           // the light stays in its plane
  }
}

TEST_CASE("planned moves keep the arms apart and out of the forbidden zones along the whole path", "[gantry][planner]") {
  const test::Rig rig(test::sim_json());
  for (std::uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    brdf::Rng rng(seed);
    std::vector<brdf::HalfDiff> dirs;
    while (dirs.size() < 20) {
      const brdf::HalfDiff hd{rng.uniform(0.01, 1.4), rng.uniform(0.07, 1.4), rng.uniform(0, std::numbers::pi)};
      const auto c = brdf::normal_cosines(hd);
      if (c.cos_light > 0.1 && c.cos_view > 0.1) dirs.push_back(hd);
    }
    const auto plan = rig.planner->plan(dirs, rig.kin->home());
    REQUIRE(plan.poses.size() == 20);
    auto prev = rig.kin->home();
    for (const auto& p : plan.poses) {
      INFO("seed " << seed << ", direction " << p.index);
      CHECK(rig.constraints->check_path(prev, p.pose.axes));
      prev = p.pose.axes;
    }
    CHECK(rig.constraints->check_path(prev, rig.kin->home()));
  }
}

TEST_CASE("a path through the other arm is caught even when both ends are fine", "[gantry][constraints]") {
  const test::Rig rig(test::sim_json());
  auto from = rig.kin->home();
  from[0] = 0;   // light azimuth
  from[1] = 40;  // light elevation
  from[2] = 0;   // camera azimuth: the same plane
  from[3] = 10;
  auto to = from;
  to[3] = 70;    // the camera sweeps through the light at 40 deg
  CHECK(rig.constraints->check_axes(from));
  CHECK(rig.constraints->check_axes(to));
  const auto c = rig.constraints->check_path(from, to);
  REQUIRE(!c);
  CHECK_THAT(c.reason, Catch::Matchers::Contains("path: light-camera separation"));
}
