#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "base/rng.h"
#include "gantry/camera_model.h"
#include "gantry/geometry.h"
#include "gantry/motion.h"
#include "sim_config.h"

namespace {


bool same_pose(const gantry::ArmDirections& a, const gantry::ArmDirections& b, double tol = 1e-9) {
  return (a.light - b.light).norm() < tol && (a.camera - b.camera).norm() < tol;
}

gantry::Joints random_joints(const gantry::Geometry& g, brdf::Rng& rng) {
  gantry::Joints q{};
  const auto roles = g.roles();
  for (std::size_t j = 0; j < roles.size(); ++j)
    q[j] = roles[j].periodic ? rng.uniform(-std::numbers::pi, std::numbers::pi) : rng.uniform(g.name() == "two_arm_spherical" ? 0.0 : -1.5, 1.5);
  return q;
}

}  // namespace

TEST_CASE("geometries: FK then IK returns the joints, IK then FK the directions", "[gantry][kinematics]") {
  for (const auto& name : gantry::geometry_names()) {
    INFO(name);
    const auto g = gantry::make_geometry(name);
    REQUIRE(g);
    brdf::Rng rng(7);
    for (int i = 0; i < 500; ++i) {
      const gantry::Joints q = random_joints(*g, rng);
      const gantry::ArmDirections a = g->forward(q);
      CHECK(std::abs(a.light.norm() - 1) < 1e-12);
      CHECK(std::abs(a.camera.norm() - 1) < 1e-12);
      const auto sols = g->inverse(a);
      REQUIRE(!sols.empty());
      bool found = false;
      for (const auto& s : sols) {
        CHECK(same_pose(g->forward(s), a));  // every solution reproduces the directions
        bool eq = true;
        for (std::size_t j = 0; j < g->roles().size(); ++j)
          eq = eq && std::abs(gantry::wrap_pi(s[j] - q[j])) < 1e-9;
        found = found || eq;
      }
      CHECK(found);  // and the original joints are among them
    }
  }
}

TEST_CASE("geometries: known poses", "[gantry][kinematics]") {
  const auto two = gantry::make_geometry("two_arm_spherical");
  // Light 30 deg from the normal at azimuth 90 deg; camera 45 deg at azimuth 180 deg.
  const auto a = two->forward({std::numbers::pi / 2, std::numbers::pi / 6, std::numbers::pi, std::numbers::pi / 4});
  CHECK(a.light.x() == Approx(0).margin(1e-12));
  CHECK(a.light.y() == Approx(0.5));
  CHECK(a.light.z() == Approx(std::sqrt(3) / 2));
  CHECK(a.camera.x() == Approx(-std::sqrt(0.5)));
  CHECK(a.camera.z() == Approx(std::sqrt(0.5)));
  const auto gon = gantry::make_geometry("goniometer");
  const auto b = gon->forward({-std::numbers::pi / 4, std::numbers::pi / 3, std::numbers::pi / 2, 0});
  CHECK(b.light.x() == Approx(-std::sqrt(0.5)));
  CHECK(b.light.y() == Approx(0).margin(1e-12));
  CHECK(b.camera.y() == Approx(std::sin(std::numbers::pi / 3)));
  CHECK(b.camera.x() == Approx(0).margin(1e-12));
}

TEST_CASE("two-arm and goniometer reach every isotropic configuration, the in-plane gantry only phi_d 0 or 180", "[gantry][kinematics]") {
  brdf::Rng rng(3);
  const auto two = gantry::make_geometry("two_arm_spherical");
  const auto gon = gantry::make_geometry("goniometer");
  const auto inp = gantry::make_geometry("in_plane");
  auto reaches = [](const gantry::Geometry& g, const brdf::HalfDiff& hd) {
    const auto lv = brdf::to_light_view(hd, 0.37);
    const gantry::ArmDirections a{lv.light, lv.view};
    for (const double psi : g.isotropic_rotations_rad(a, 24)) {
      const gantry::ArmDirections r{gantry::rotate_about_normal(a.light, psi), gantry::rotate_about_normal(a.camera, psi)};
      for (const auto& q : g.inverse(r)) {
        const auto f = g.forward(q);
        const auto back = brdf::from_light_view(f.light, f.camera).hd;
        if (std::abs(back.theta_h_rad - hd.theta_h_rad) < 1e-9 && std::abs(back.theta_d_rad - hd.theta_d_rad) < 1e-9)
          return true;
      }
    }
    return false;
  };
  for (int i = 0; i < 300; ++i) {
    const brdf::HalfDiff hd{rng.uniform(0.01, 1.2), rng.uniform(0.01, 1.2), rng.uniform(0.05, 2 * std::numbers::pi - 0.05)};
    const auto c = brdf::normal_cosines(hd);
    if (c.cos_light < 0.05 || c.cos_view < 0.05) continue;
    CHECK(reaches(*two, hd));
    CHECK(reaches(*gon, hd));
    const bool in_plane = std::abs(std::sin(hd.phi_d_rad)) < 1e-12;
    CHECK(reaches(*inp, hd) == in_plane);
  }
  for (const double pd : {0.0, std::numbers::pi}) CHECK(reaches(*inp, {0.4, 0.3, pd}));
}

TEST_CASE("trapezoidal motion model", "[gantry][motion]") {
  // v = 20, a = 40: reaching v takes 0.5 s and 5 units.
  CHECK(gantry::trapezoid_time_s(100, 20, 40) == Approx(100.0 / 20 + 0.5));
  CHECK(gantry::trapezoid_time_s(5, 20, 40) == Approx(2 * std::sqrt(5.0 / 40)));  // triangular
  CHECK(gantry::trapezoid_time_s(-100, 20, 40) == Approx(5.5));
  CHECK(gantry::trapezoid_time_s(0, 20, 40) == 0);
  CHECK(gantry::trapezoid_position(100, 20, 40, 0.5) == Approx(5));
  CHECK(gantry::trapezoid_position(100, 20, 40, 5.5) == Approx(100));
  CHECK(gantry::trapezoid_position(100, 20, 40, 2.75) == Approx(50));
  // Axes move together: the slowest sets the time; settle only when something moves.
  const test::Rig rig(test::sim_json());
  auto from = rig.kin->home();
  auto to = from;
  CHECK(gantry::move_time_s(rig.config, from, to) == 0);
  to[0] += 90;  // light_az: 20 deg/s, 40 deg/s^2
  to[1] += 10;  // light_el: 15 deg/s, 30 deg/s^2
  CHECK(gantry::move_time_s(rig.config, from, to) == Approx(90.0 / 20 + 0.5 + rig.config.measurement.settle_s));
}

TEST_CASE("constraints: separation, grazing, forbidden zones, soft limits, angular resolution", "[gantry][constraints]") {
  const test::Rig rig(test::sim_json());
  const auto& c = *rig.constraints;
  auto check = [&](double zl, double al, double zc, double ac) {
    return c.check_directions({gantry::direction_from_angles(zl, al), gantry::direction_from_angles(zc, ac)});
  };
  const double d = std::numbers::pi / 180;
  CHECK(check(30 * d, 0, 30 * d, std::numbers::pi));
  CHECK_THAT(check(30 * d, 0, 36 * d, 0).reason, Catch::Matchers::Contains("separation 6.00 deg below the minimum 7.50 deg"));
  CHECK_THAT(check(88 * d, 0, 30 * d, std::numbers::pi).reason, Catch::Matchers::Contains("light zenith 88.00 deg beyond the limit"));
  // theta_h = 0.1 deg: reachable, but finer than the gantry resolves.
  CHECK(check(30.1 * d, 0, 29.9 * d, std::numbers::pi));
  CHECK_THAT(c.check_resolution({0.1 * d, 30 * d, 0}).reason, Catch::Matchers::Contains("below the angular resolution"));
  CHECK(c.check_resolution({0.3 * d, 30 * d, 0}));
  CHECK(gantry::Constraints::angular_resolution_rad(rig.config) == Approx(0.5 * (std::atan(2.5 / 700) + std::atan((75.0 / 32 + 1.5) / 600))));
  // The camera may not enter the tile rail zone (azimuth 85..95, zenith 70..90).
  auto axes = rig.kin->home();
  axes[2] = 90;
  axes[3] = 80;
  CHECK_THAT(c.check_axes(axes).reason, Catch::Matchers::Contains("tile slide rail"));
  axes[2] = 210;
  CHECK_THAT(c.check_axes(axes).reason, Catch::Matchers::Contains("axis cam_az target 210.0000 deg outside its soft limits [-200, 200]"));
  CHECK(c.check_axes(rig.kin->home()));
}

TEST_CASE("the dark frames' window holds the ROI's region from every camera direction, and is small", "[gantry][camera]") {
  const test::Rig rig(test::sim_json());
  const gantry::CameraConfig& cam = rig.config.camera;
  const gantry::Region w = gantry::roi_window(cam, rig.config.sample, 10);
  brdf::Rng rng(5);
  for (int i = 0; i < 2000; ++i) {
    // Any direction of the open hemisphere, the grid's steps avoided.
    const double t = std::acos(rng.uniform(std::cos(1.5620), 1.0)), a = rng.uniform(0, 2 * std::numbers::pi);
    const gantry::Region r =
        gantry::roi_region(cam, rig.config.sample, gantry::camera_pose(cam, {std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t)}), 2);
    CAPTURE(t, a, r.x, r.y, r.width, r.height, w.x, w.y, w.width, w.height);
    REQUIRE(r.x >= w.x);
    REQUIRE(r.y >= w.y);
    REQUIRE(r.x + r.width <= w.x + w.width);
    REQUIRE(r.y + r.height <= w.y + w.height);
  }
  // Seen from the normal the region is the largest: the window is it and its margin, far below the sensor.
  const gantry::Region normal = gantry::roi_region(cam, rig.config.sample, gantry::camera_pose(cam, Eigen::Vector3d::UnitZ()), 10);
  CHECK(w.width <= normal.width + 4);
  CHECK(w.height <= normal.height + 4);
  CHECK(static_cast<double>(w.width) * w.height < 0.05 * cam.width_px * cam.height_px);
}
