#include <catch2/catch.hpp>

#include <cmath>

#include "brdf/analytic/generator.h"
#include "brdf/direction_sets.h"
#include "sim_config.h"
#include "gantryd/engine/backends.h"
#include "gantryd/engine/measurement.h"
#include "gantryd/engine/scanner.h"
#include "sim/world.h"

using Catch::Matchers::Contains;

namespace {

// A scan of Table 1 (n directions) on the simulated gantry with an analytic material.
struct ScanRig {
  test::Rig rig;
  std::shared_ptr<brdf::analytic::AnalyticMaterial> material;
  gantry::daemon::Devices dev;
  gantry::daemon::Scanner scanner;
  gantry::Plan plan;
  ScanRig(const nlohmann::json& j, int n, int material_index = 0)
      : rig(j),
        material(std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(material_index, 5))),
        dev(gantry::daemon::make_devices(rig.config, {material, nullptr})),
        scanner(*rig.planner, dev),
        plan(rig.planner->plan(brdf::table1_directions(n), rig.kin->home())) {}
};

nlohmann::json with_faults(nlohmann::json faults) {
  auto j = test::sim_json();
  j["simulation"]["faults"] = std::move(faults);
  return j;
}

}  // namespace

TEST_CASE("scan: calibrated samples match the ground truth within their uncertainty", "[scan]") {
  ScanRig s(test::sim_json(), 10);
  const auto r = s.scanner.run(s.plan);
  REQUIRE(!r.error);
  REQUIRE(r.samples.size() == 10);
  CHECK(r.calibrations_done == 1);
  CHECK(r.homing_runs == 1);
  for (const auto& smp : r.samples) {
    // The recorded direction is the one reached: close to the plan, but not the plan itself.
    CHECK(std::abs(smp.measured.theta_d_rad - smp.planned.theta_d_rad) < 0.002);
    CHECK(smp.read_back != smp.planned_axes);
    const brdf::Rgb truth = s.material->eval(smp.measured);
    for (int c = 0; c < 3; ++c) {
      INFO("sample " << smp.index << " channel " << c << ": " << smp.value.f[c] << " vs " << truth[c] << " +- "
                     << smp.value.sigma[c]);
      CHECK(smp.value.sigma[c] > 0);
      CHECK(std::abs(smp.value.f[c] - truth[c]) < 5 * smp.value.sigma[c] + 0.01 * truth[c]);
    }
  }
}

TEST_CASE("scan: a second scan skips homing, dark frames and the still-valid calibration", "[scan]") {
  ScanRig s(test::sim_json(), 5);
  const auto first = s.scanner.run(s.plan);
  REQUIRE(!first.error);
  const auto second = s.scanner.run(s.plan);
  REQUIRE(!second.error);
  CHECK(second.homing_runs == 0);
  CHECK(second.calibrations_done == 0);
  CHECK(second.dark_s == 0);
  CHECK(second.warmup_s == 0);
  CHECK(second.homing_s == 0);
  // Repeatable within the simulated noise.
  for (std::size_t i = 0; i < first.samples.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double sd = std::hypot(first.samples[i].value.sigma[c], second.samples[i].value.sigma[c]);
      CHECK(std::abs(first.samples[i].value.f[c] - second.samples[i].value.f[c]) < 5 * sd + 1e-3 * first.samples[i].value.f[c]);
    }
  // Only axes not in place move: the tour starts and ends at home, so a pose repeated costs nothing.
  std::vector<gantry::hw::Axis*> axes;
  for (auto& a : s.dev.axes) axes.push_back(a.get());
  gantry::daemon::MotionController m(*s.rig.constraints, axes, *s.dev.clock);
  gantry::daemon::MotionReport rep;
  REQUIRE(m.move_to(s.plan.poses[0].pose.axes, &rep));
  const int moved = rep.axes_moved;
  REQUIRE(m.move_to(s.plan.poses[0].pose.axes, &rep));
  CHECK(moved > 0);
  CHECK(rep.axes_moved == moved);
  // A calibration older than max_age_s is repeated.
  s.dev.clock->wait_s(s.rig.config.tile.max_age_s + 1);
  const auto third = s.scanner.run(s.plan);
  REQUIRE(!third.error);
  CHECK(third.calibrations_done == 1);
}

TEST_CASE("scan: the motion controller refuses a target the constraints reject", "[scan]") {
  ScanRig s(test::sim_json(), 3);
  std::vector<gantry::hw::Axis*> axes;
  for (auto& a : s.dev.axes) axes.push_back(a.get());
  gantry::daemon::MotionController m(*s.rig.constraints, axes, *s.dev.clock);
  REQUIRE(m.connect());
  REQUIRE(m.home());
  auto bad = s.rig.kin->home();
  bad[1] = 30;  // light 30 deg from the normal at azimuth 0
  bad[2] = 0;
  bad[3] = 33;  // camera at the same azimuth, 3 deg further
  const auto st = m.move_to(bad);
  REQUIRE(!st);
  CHECK_THAT(st.fault().message, Contains("move refused: light-camera separation 3.00 deg below the minimum 7.50 deg"));
  // Both ends fine, but the camera would sweep through the light: refused, nothing moved.
  auto from = s.rig.kin->home();
  from[0] = 0;
  from[1] = 40;
  from[2] = 0;
  from[3] = 10;
  REQUIRE(m.move_to(from));
  auto to = from;
  to[3] = 70;
  const auto through = m.move_to(to);
  REQUIRE(!through);
  CHECK_THAT(through.fault().message, Contains("move refused: path: light-camera separation"));
  CHECK(std::abs(m.positions().value()[3] - 10) < 0.1);
}

TEST_CASE("scan: injected faults are recovered from and reported", "[scan][faults]") {
  const auto j = with_faults({{{"device", "light_az"}, {"kind", "stall"}, {"at", 3}},
                              {{"device", "cam_el"}, {"kind", "timeout"}, {"at", 4}},
                              {{"device", "cam_az"}, {"kind", "alarm"}, {"at", 2}},
                              {{"device", "light_el"}, {"kind", "disconnect"}, {"at", 5}},
                              {{"device", "camera"}, {"kind", "dropped_frame"}, {"at", 12}},
                              {{"device", "camera"}, {"kind", "corrupt_frame"}, {"at", 15}}});
  ScanRig s(j, 10);
  const auto r = s.scanner.run(s.plan);
  INFO(r.error.value_or(""));
  REQUIRE(!r.error);
  CHECK(r.samples.size() == 10);
  CHECK(s.dev.sim_world->faults().injected() == 6);
  std::string all;
  for (const auto& t : r.motion.recovered) all += t + "\n";
  CHECK_THAT(all, Contains("light_az: alarm: following error"));
  CHECK_THAT(all, Contains("cam_el: timeout"));
  CHECK_THAT(all, Contains("cam_az: alarm: drive fault"));
  CHECK_THAT(all, Contains("light_el: disconnected"));
  CHECK(r.frames_retried == 2);
  // The stalled axis lost its home and was homed again.
  CHECK(r.homing_runs >= 2);
  // Values are still right.
  for (const auto& smp : r.samples) {
    const brdf::Rgb truth = s.material->eval(smp.measured);
    CHECK(std::abs(smp.value.f[1] - truth[1]) < 5 * smp.value.sigma[1] + 0.01 * truth[1]);
  }
}

TEST_CASE("scan: a fault that keeps coming ends the scan with what failed, keeping the samples", "[scan][faults]") {
  SECTION("lamp failure") {
    ScanRig s(with_faults({{{"device", "light"}, {"kind", "failure"}, {"at", 12}}}), 10);
    std::vector<int> journal;
    gantry::daemon::ScanHooks hooks;
    hooks.on_sample = [&](const gantry::daemon::ScanSample& x) { journal.push_back(x.index); };
    const auto r = s.scanner.run(s.plan, hooks);
    REQUIRE(r.error);
    CHECK_THAT(*r.error, Contains("light: alarm: lamp failure"));
    CHECK(!r.samples.empty());
    CHECK(r.samples.size() < 10);
    CHECK(journal.size() == r.samples.size());
  }
  SECTION("an axis that always stalls") {
    ScanRig s(with_faults({{{"device", "cam_az"}, {"kind", "stall"}, {"probability", 1.0}}}), 5);
    const auto r = s.scanner.run(s.plan);
    REQUIRE(r.error);
    CHECK_THAT(*r.error, Contains("cam_az: alarm: following error"));
    CHECK_THAT(*r.error, Contains("after 2 retries"));
  }
  SECTION("a camera that drops every frame") {
    ScanRig s(with_faults({{{"device", "camera"}, {"kind", "dropped_frame"}, {"probability", 1.0}}}), 5);
    const auto r = s.scanner.run(s.plan);
    REQUIRE(r.error);
    CHECK_THAT(*r.error, Contains("camera: timeout: no frame within"));
    CHECK_THAT(*r.error, Contains("after 3 retries"));
  }
}

namespace {

// An axis whose moves never report done: a fault no recovery clears (FaultKind::failed).
class NeverArrives final : public gantry::hw::Axis {
 public:
  explicit NeverArrives(std::unique_ptr<gantry::hw::Axis> a) : a_(std::move(a)) {}
  const gantry::hw::AxisSpec& spec() const override { return a_->spec(); }
  gantry::hw::Status connect() override { return a_->connect(); }
  gantry::hw::Result<gantry::hw::DeviceInfo> info() override { return a_->info(); }
  gantry::hw::Status start_homing() override { return a_->start_homing(); }
  gantry::hw::Status start_move(double p) override {
    moved_ = true;
    return a_->start_move(p);
  }
  gantry::hw::Status wait_idle(double t) override {
    if (moved_) return gantry::hw::Fault{gantry::hw::FaultKind::failed, a_->spec().name, "drive reports an internal error"};
    return a_->wait_idle(t);
  }
  gantry::hw::Result<gantry::hw::AxisState> state() override { return a_->state(); }
  gantry::hw::Status stop() override { return a_->stop(); }
  gantry::hw::Status reset_alarm() override { return a_->reset_alarm(); }

 private:
  std::unique_ptr<gantry::hw::Axis> a_;
  bool moved_ = false;
};

}  // namespace

TEST_CASE("scan: a fault that aborts the scan leaves every axis stopped", "[scan][faults]") {
  test::Rig rig(test::sim_json());
  auto material = std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(0, 5));
  auto dev = gantry::daemon::make_devices(rig.config, {material, nullptr});
  dev.axes[0] = std::make_unique<NeverArrives>(std::move(dev.axes[0]));  // light_az, the first to start
  gantry::daemon::Scanner scanner(*rig.planner, dev);
  const auto r = scanner.run(rig.planner->plan(brdf::table1_directions(5), rig.kin->home()));
  REQUIRE(r.error);
  CHECK_THAT(*r.error, Contains("light_az: failed: drive reports an internal error"));
  for (const auto& a : dev.axes) {
    CAPTURE(a->spec().name);
    CHECK(!a->state()->moving);
  }
}

TEST_CASE("scan: a mono 16-bit camera measures the luminance mix of the channels", "[scan]") {
  auto j = test::sim_json();
  j["camera"]["sensor"] = "mono";
  j["camera"]["bits"] = 16;
  j["camera"]["backend"]["black_level_dn"] = 1024;
  j["camera"]["backend"]["e_per_dn"] = 10000.0 / 60000.0;
  ScanRig s(j, 5, 3);
  const auto r = s.scanner.run(s.plan);
  REQUIRE(!r.error);
  REQUIRE(r.samples.size() == 5);
  for (const auto& smp : r.samples) {
    const brdf::Rgb t = s.material->eval(smp.measured);
    const double lum = 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2];
    // The tile is grey, so the calibration maps the mono signal to the luminance-weighted f_r.
    CHECK(smp.value.f[0] == smp.value.f[1]);
    CHECK(smp.value.f[1] == smp.value.f[2]);
    CHECK(std::abs(smp.value.f[1] - lum) < 5 * smp.value.sigma[1] + 0.01 * lum);
  }
}

TEST_CASE("calibration: an implausible white-tile gain is refused with its values and the limit", "[scan][calibration]") {
  gantry::daemon::ChannelSignal tile;
  gantry::daemon::Calibration c;
  c.k = {0.5, 0.8, 0.3};
  c.k_sigma = {0.001, 0.001, 0.001};
  CHECK(gantry::daemon::check_calibration(c, tile));
  c.k = {-0.039, 0.081, -0.0004};  // the gains a foreign peer's dark frames gave
  auto s = gantry::daemon::check_calibration(c, tile);
  REQUIRE(!s);
  CHECK_THAT(s.fault().message, Contains("white-tile gain K = [-0.039, 0.081, -0.0004] DN/us: channel R is not above 0"));
  CHECK_THAT(s.fault().message, Contains("nothing is scanned on it"));
  c.k = {0.5, std::nan(""), 0.3};
  CHECK_THAT(gantry::daemon::check_calibration(c, tile).fault().message, Contains("channel G is not finite"));
  c.k = {0.5, 0.8, 0.3};
  c.k_sigma = {0.001, 0.08, 0.001};
  CHECK_THAT(gantry::daemon::check_calibration(c, tile).fault().message, Contains("channel G is uncertain by 10 % (at most 5 %)"));
  c.k_sigma = {0.001, 0.001, 0.001};
  c.k = {0.5, 0.8, 0.001};
  c.k_sigma = {0.001, 0.001, 0.00001};
  CHECK_THAT(gantry::daemon::check_calibration(c, tile).fault().message, Contains("channels differ 800-fold (at most 20-fold"));
  c.k = {0.5, 0.8, 0.3};
  tile.underexposed = true;
  CHECK_THAT(gantry::daemon::check_calibration(c, tile).fault().message, Contains("underexposed"));
}

namespace {

// A camera whose lens is capped while the light is on: the dark frames are right, every lit frame is
// black (below the dark level), so the white tile gives a negative gain.
class CappedWhenLit final : public gantry::hw::Camera {
 public:
  CappedWhenLit(std::unique_ptr<gantry::hw::Camera> c, gantry::hw::Light& light) : c_(std::move(c)), light_(light) {}
  gantry::hw::Status connect() override { return c_->connect(); }
  gantry::hw::Result<gantry::hw::DeviceInfo> info() override { return c_->info(); }
  gantry::hw::Result<gantry::hw::CameraLimits> limits() override { return c_->limits(); }
  gantry::hw::Status set_exposure_us(double e) override { return c_->set_exposure_us(e); }
  gantry::hw::Status set_gain_db(double g) override { return c_->set_gain_db(g); }
  gantry::hw::Status set_region(const gantry::hw::Region& r) override { return c_->set_region(r); }
  gantry::hw::Status set_pixel_format(gantry::hw::PixelFormat f) override { return c_->set_pixel_format(f); }
  gantry::hw::Status trigger() override { return c_->trigger(); }
  gantry::hw::Result<gantry::hw::Frame> grab(double timeout_s) override {
    auto f = c_->grab(timeout_s);
    const auto st = light_.state();
    if (!f || !st || !st->on) return f;
    gantry::hw::Frame black = f.value();
    std::fill(black.pixels.begin(), black.pixels.end(), 0);
    black.checksum = gantry::hw::frame_checksum(black.pixels);
    return black;
  }
  gantry::hw::Result<gantry::hw::CameraStats> stats() override { return c_->stats(); }
  gantry::hw::Status standby() override { return c_->standby(); }

 private:
  std::unique_ptr<gantry::hw::Camera> c_;
  gantry::hw::Light& light_;
};

}  // namespace

TEST_CASE("scan: a white tile that gives no light ends the calibration, and nothing is scanned", "[scan][calibration]") {
  ScanRig s(test::sim_json(), 5);
  s.dev.camera = std::make_unique<CappedWhenLit>(std::move(s.dev.camera), *s.dev.light);
  gantry::daemon::Scanner scanner(*s.rig.planner, s.dev);
  const auto r = scanner.run(s.plan);
  REQUIRE(r.error);
  CHECK_THAT(*r.error, Contains("calibration: failed: white-tile gain K = [-"));
  CHECK(r.samples.empty());
}

TEST_CASE("scan: a drive that reboots within the outage budget does not end the scan, one that stays away does", "[scan][faults]") {
  SECTION("gone for 0.6 s, budget 10 s: reconnected with backoff, the scan completes") {
    ScanRig s(with_faults({{{"device", "light_el"}, {"kind", "outage"}, {"at", 3}, {"duration_s", 0.6}}}), 5);
    const auto r = s.scanner.run(s.plan);
    INFO(r.error.value_or(""));
    REQUIRE(!r.error);
    CHECK(r.samples.size() == 5);
    REQUIRE(r.motion.outages.size() == 1);
    CHECK(r.motion.outages[0].device == "light_el");
    CHECK(r.motion.outages[0].gone_s >= 0.6);
    CHECK(r.motion.outages[0].gone_s < 0.6 + 1.5);  // the backoff's last pause is at most 1 s
  }
  SECTION("gone for 30 s, budget 0.5 s: the scan ends naming the axis and how long it was gone") {
    auto j = with_faults({{{"device", "light_el"}, {"kind", "outage"}, {"at", 3}, {"duration_s", 30}}});
    j["measurement"]["outage_budget_s"] = 0.5;
    ScanRig s(j, 5);
    const auto r = s.scanner.run(s.plan);
    REQUIRE(r.error);
    CHECK_THAT(*r.error, Contains("light_el: disconnected") && Contains("beyond the outage budget of 0.5 s, /measurement/outage_budget_s"));
    for (const auto& f : r.motion.recovered) CHECK_THAT(f, !Contains("light_el: disconnected"));  // what ended the scan is not "recovered"
    CHECK(r.samples.size() < 5);
  }
}
