#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <set>
#include <thread>

#include <omp.h>

#include "brdf/analytic/generator.h"
#include "gantry/motion.h"
#include "sim_config.h"
#include "gantryd/engine/backends.h"
#include "sim/world.h"

using Catch::Matchers::Contains;

namespace {

struct SimRig {
  test::Rig rig;
  gantry::daemon::Devices dev;
  explicit SimRig(const nlohmann::json& j = test::sim_json())
      : rig(j),
        dev(gantry::daemon::make_devices(
            rig.config, {std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(0, 5)), nullptr})) {}
  gantry::hw::Axis& axis(int i) { return *dev.axes[i]; }
};

}  // namespace

TEST_CASE("sim axis: homing first, soft limits refused, trapezoidal timing on the virtual clock", "[sim][axis]") {
  SimRig s;
  auto& ax = s.axis(0);  // light_az: 20 deg/s, 40 deg/s^2, limits [-200, 200]
  CHECK(ax.start_move(10).fault().kind == gantry::hw::FaultKind::disconnected);
  REQUIRE(ax.connect());
  const auto not_homed = ax.start_move(10);
  REQUIRE(!not_homed);
  CHECK(not_homed.fault().kind == gantry::hw::FaultKind::not_ready);
  REQUIRE(ax.start_homing());
  REQUIRE(ax.wait_idle(60));
  CHECK(ax.state()->homed);
  const auto out = ax.start_move(250);
  REQUIRE(!out);
  CHECK(out.fault().kind == gantry::hw::FaultKind::invalid_argument);
  CHECK_THAT(out.fault().describe(), Contains("light_az: invalid argument: target 250.0000 outside the soft limits [-200, 200]"));
  const double t0 = s.dev.clock->now_s();
  REQUIRE(ax.start_move(90));
  CHECK(ax.state()->moving);
  REQUIRE(ax.wait_idle(60));
  CHECK(s.dev.clock->now_s() - t0 == Approx(gantry::trapezoid_time_s(90, 20, 40)).epsilon(1e-3));
  const auto st = ax.state().value();
  CHECK(!st.moving);
  CHECK(std::abs(st.position - 90) < 0.06);  // positioning error sd 0.01 deg, encoder 0.001 deg
  CHECK(std::abs(st.position * 1000 - std::round(st.position * 1000)) < 1e-6);
  // A wait shorter than the move times out and the axis keeps going; stop() halts it from any state.
  REQUIRE(ax.start_move(-90));
  const auto w = ax.wait_idle(1.0);
  REQUIRE(!w);
  CHECK(w.fault().kind == gantry::hw::FaultKind::timeout);
  REQUIRE(ax.stop());
  const auto stopped = ax.state().value();
  CHECK(!stopped.moving);
  CHECK(stopped.position < 90);
  CHECK(stopped.position > 60);
}

TEST_CASE("sim camera: validated settings, software trigger, grab timeout, Bayer regions", "[sim][camera]") {
  SimRig s;
  auto& cam = *s.dev.camera;
  REQUIRE(cam.connect());
  const auto e = cam.set_exposure_us(5);
  REQUIRE(!e);
  CHECK_THAT(e.fault().describe(), Contains("ExposureTime 5.000 us outside [20, 2e+06]"));
  CHECK(!cam.set_gain_db(30));
  CHECK_THAT(cam.set_region({1, 0, 64, 64}).fault().message, Contains("even"));
  CHECK(!cam.set_region({1250, 0, 64, 64}));
  CHECK(!cam.set_pixel_format(gantry::hw::PixelFormat::mono16));
  REQUIRE(cam.set_region({600, 480, 64, 64}));
  // No trigger: grab waits its timeout (virtual time) and says so.
  const double t0 = s.dev.clock->now_s();
  const auto none = cam.grab(2.0);
  REQUIRE(!none);
  CHECK(none.fault().kind == gantry::hw::FaultKind::timeout);
  CHECK(s.dev.clock->now_s() - t0 == Approx(2.0));
  // Dark frame (light off, axes anywhere): black level plus read noise.
  for (auto& a : s.dev.axes) REQUIRE(a->connect());
  REQUIRE(cam.set_exposure_us(1000));
  REQUIRE(cam.trigger());
  const auto f = cam.grab(1.0);
  REQUIRE(f);
  CHECK(f->pixels.size() == 64 * 64);
  CHECK(f->checksum == gantry::hw::frame_checksum(f->pixels));
  double mean = 0;
  for (auto p : f->pixels) mean += p;
  mean /= f->pixels.size();
  CHECK(mean == Approx(64).margin(1.0));
}

TEST_CASE("sim camera: a frame's noise is the same whatever the thread count", "[sim][camera]") {
  // Rows render in parallel, each from its own place in the noise sequence (sim_camera.cpp).
  auto frame = [](int threads) {
    SimRig s;
    auto& cam = *s.dev.camera;
    for (auto& a : s.dev.axes) REQUIRE(a->connect());
    REQUIRE(cam.connect());
    REQUIRE(cam.set_exposure_us(1000));
    const int before = omp_get_max_threads();
    omp_set_num_threads(threads);
    REQUIRE(cam.trigger());
    omp_set_num_threads(before);
    auto f = cam.grab(1.0);
    REQUIRE(f);
    return f->pixels;
  };
  const auto one = frame(1), two = frame(2), three = frame(3);
  REQUIRE(one.size() == 1280u * 1024u);
  CHECK(one == two);
  CHECK(one == three);
  CHECK(std::set<std::uint16_t>(one.begin(), one.end()).size() > 10);  // noise, not a constant frame
}

TEST_CASE("sim light: warm-up drift and lamp failure", "[sim][light]") {
  auto j = test::sim_json();
  j["simulation"]["faults"] = {{{"device", "light"}, {"kind", "failure"}, {"at", 3}}};
  SimRig s(j);
  auto& light = *s.dev.light;
  REQUIRE(light.connect());
  REQUIRE(light.set_on(true));
  CHECK(s.dev.sim_world->light_output() == Approx(1 - 0.03));
  s.dev.clock->wait_s(60);
  CHECK(s.dev.sim_world->light_output() == Approx(1 - 0.03 * std::exp(-1.0)));
  CHECK(light.state()->lamp_ok);
  CHECK(light.state()->on_time_s == Approx(60));
  const auto st = light.state();  // the third state query: the lamp dies
  REQUIRE(st);
  CHECK(!st->lamp_ok);
  CHECK(s.dev.sim_world->light_output() == 0);
  CHECK(light.set_on(true).fault().kind == gantry::hw::FaultKind::alarm);
}

TEST_CASE("fault plans from config are validated", "[sim][faults]") {
  auto j = test::sim_json();
  j["simulation"]["faults"] = {{{"device", "light_az"}, {"kind", "dropped_frame"}, {"at", 1}}};
  CHECK_THROWS_WITH(SimRig(j), Contains("/simulation/faults/0/kind = \"dropped_frame\": must be one of: stall, timeout, alarm, disconnect"));
  j["simulation"]["faults"] = {{{"device", "laser"}, {"kind", "failure"}, {"at", 1}}};
  CHECK_THROWS_WITH(SimRig(j), Contains("/simulation/faults/0/device = \"laser\""));
  j["simulation"]["faults"] = {{{"device", "camera"}, {"kind", "dropped_frame"}, {"at", 1}, {"probability", 0.5}}};
  CHECK_THROWS_WITH(SimRig(j), Contains("exactly one of \"at\" and \"probability\""));
}

TEST_CASE("backends: unknown names and bad backend parameters are config errors", "[sim][backends]") {
  auto j = test::sim_json();
  j["axes"][3]["backend"]["type"] = "modbus-typo";
  const auto g = gantry::parse_gantry_config(j, "t.json");
  auto mat = std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(0, 5));
  CHECK_THROWS_WITH(gantry::daemon::make_devices(g, {mat, nullptr}), Contains("/axes/3/backend/type = \"modbus-typo\": unknown backend"));
  j = test::sim_json();
  j["axes"][0]["backend"]["positioning_error_sd"] = -1;
  const auto g2 = gantry::parse_gantry_config(j, "t.json");
  CHECK_THROWS_WITH(gantry::daemon::make_devices(g2, {mat, nullptr}), Contains("/axes/0/backend/positioning_error_sd = -1: must lie within [0, 10]"));
}

TEST_CASE("sim backends: every physical field has bounds (no denormal, astronomic or impossible device)", "[sim][backends]") {
  auto mat = std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(0, 5));
  const auto error = [&](const nlohmann::json& j) -> std::string {
    try {
      const auto g = gantry::parse_gantry_config(j, "t.json");
      gantry::daemon::make_devices(g, {mat, nullptr});
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  auto j = test::sim_json();
  j["axes"][0]["backend"]["encoder_resolution"] = 1e308;
  CHECK_THAT(error(j), Contains("/axes/0/backend/encoder_resolution = 1e+308: must lie within [0, 1]"));
  j["axes"][0]["backend"]["encoder_resolution"] = 0.5;  // coarser than twice the axis's 0.05 deg tolerance
  CHECK_THAT(error(j), Contains("/axes/0/backend/encoder_resolution = 0.5: must be at most 0.1"));
  j = test::sim_json();
  j["axes"][1]["backend"]["positioning_error_sd"] = 1e300;
  CHECK_THAT(error(j), Contains("/axes/1/backend/positioning_error_sd = 1e+300: must lie within [0, 10]"));
  j = test::sim_json();
  j["simulation"]["time_scale"] = 5e-324;  // the clock overflowed to inf
  CHECK_THAT(error(j), Contains("/simulation/time_scale = 5e-324: must be 0 (virtual time) or within [0.0001, 10]"));
  j = test::sim_json();
  j["simulation"]["seed"] = 1e30;
  CHECK_THAT(error(j), Contains("/simulation/seed"));
  j = test::sim_json();
  j["camera"]["backend"]["readout_s"] = 1e300;
  CHECK_THAT(error(j), Contains("/camera/backend/readout_s = 1e+300: must lie within [0, 10]"));
  j = test::sim_json();
  j["camera"]["backend"]["full_well_e"] = 5e-324;
  CHECK_THAT(error(j), Contains("/camera/backend/full_well_e = 5e-324: must lie within [100, 1e+08]"));
  j = test::sim_json();
  j["camera"]["backend"]["read_noise_e"] = 5000;  // half the 10000 e- full well
  CHECK_THAT(error(j), Contains("/camera/backend/read_noise_e = 5000: must be at most 1000"));
  j = test::sim_json();
  j["camera"]["backend"]["e_per_dn"] = 1e-300;
  CHECK_THAT(error(j), Contains("/camera/backend/e_per_dn"));
  // Sensor size: the config's bound (any camera), then the simulated one's (every pixel rendered).
  j = test::sim_json();
  j["camera"]["width_px"] = j["camera"]["height_px"] = 16384;
  j["camera"]["min_roi_pixels"] = 300;
  CHECK_THAT(error(j), Contains("/camera/height_px = 16384: width_px x height_px = 268435456 px, at most 67108864"));
  j["camera"]["width_px"] = j["camera"]["height_px"] = 8192;
  CHECK_THAT(error(j), Contains("t.json: /camera/width_px x height_px = 8192 x 8192: the simulated camera renders at most 16777216 px"));
  j = test::sim_json();
  j["light"]["backend"]["warmup_time_constant_s"] = 5e-324;
  CHECK_THAT(error(j), Contains("/light/backend/warmup_time_constant_s = 5e-324: must lie within [0.001, 86400]"));
  j = test::sim_json();
  j["white_tile"]["factor"] = {1e-300, 1, 1, 1, 1};
  CHECK_THAT(error(j), Contains("/white_tile/factor"));
  CHECK_THAT(error(j), Contains("must lie within [0.25, 4]"));
  j = test::sim_json();
  j["white_tile"]["reflectance"] = {1e-300, 0.9, 0.9};
  CHECK_THAT(error(j), Contains("/white_tile/reflectance"));
  CHECK(error(test::sim_json()).empty());
}

TEST_CASE("sim clock: skipping waits moves scaled time on at once, and time still runs between them", "[sim][clock]") {
  gantry::sim::SimClock c(0.02);
  c.skip_waits(true);
  const double real0 = gantry::hw::steady_now_s(), t0 = c.now_s();
  c.wait_s(300);  // a lamp's warm-up
  c.pause_real_s(0.005);  // a driver's pause between polls: 0.25 s of gantry time at 50 x
  const double real_s = gantry::hw::steady_now_s() - real0;
  CHECK(real_s < 0.5);
  CHECK(c.now_s() - t0 >= 300.25);
  CHECK(c.now_s() - t0 <= 300.25 + (gantry::hw::steady_now_s() - real0) / 0.02 + 1e-9);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // and on its own, at 50 x real time
  CHECK(c.now_s() - t0 >= 300.25 + 0.9);
  gantry::sim::SimClock flowing(0.02);  // off: a wait is slept
  const double real1 = gantry::hw::steady_now_s();
  flowing.wait_s(2.5);
  CHECK(gantry::hw::steady_now_s() - real1 >= 0.05 - 1e-3);
  gantry::sim::SimClock virtual_clock(0);  // virtual time ignores it: a wait is its own duration
  virtual_clock.skip_waits(true);
  virtual_clock.wait_s(5);
  CHECK(virtual_clock.now_s() == 5);
}

TEST_CASE("sim clock: time scale 0 is instant, a positive scale runs by itself at 1/scale x real time", "[sim][clock]") {
  gantry::sim::SimClock instant(0), scaled(0.01);
  const auto t0 = std::chrono::steady_clock::now();
  instant.wait_s(1000);
  CHECK(instant.now_s() == 1000);
  CHECK(instant.now_s() == 1000);  // virtual time stands still between waits
  scaled.wait_s(5);
  const double real_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(scaled.now_s() >= 5);
  CHECK(real_s >= 0.05);  // at least 5 s x 0.01 of real time passed
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  CHECK(scaled.now_s() >= 7);  // 20 ms of real time are 2 s of simulated time, without a wait
}
