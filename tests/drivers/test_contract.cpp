// The behaviour every backend of an interface must show (hw/include/gantry/hw/*.h), run against the
// simulated devices and against every driver through its protocol peer. One template test per
// interface; the fixtures below say how to reach each backend and how to make it fail.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <thread>

#include "gige_rig.h"
#include "grbl_rig.h"
#include "light_rig.h"
#include "modbus_rig.h"
#include "pymodbus_rig.h"
#include "sim/sim_light.h"

using Catch::Matchers::Contains;
namespace hw = gantry::hw;
namespace peers = gantry::sim::peers;

namespace {

// ---- axes ----

struct SimAxisFixture {
  test::SimRig sim{test::sim_config_json(0)};  // virtual time
  std::shared_ptr<gantry::sim::SimAxis> a = sim.motor("light_az");
  hw::Axis& axis() { return *a; }
  double near_target() const { return 30; }
  double far_target() const { return 180; }
  double short_wait_s() const { return 1.0; }
  void raise_alarm() {
    sim.world->faults().add({"light_az", gantry::sim::InjectedFault::alarm, sim.world->faults().count("light_az") + 1, 0});
    REQUIRE(!a->start_move(near_target()));
  }
};

template <const char* Family, const char* Transport>
struct ModbusFixture {
  test::ModbusRig rig{Family, Transport};
  hw::Axis& axis() { return *rig.axis; }
  double near_target() const { return 30; }
  double far_target() const { return 180; }
  double short_wait_s() const { return 1.0; }
  void raise_alarm() { rig.drive->raise_alarm(std::string(Family) == "az" ? 0x30 : 0x2310); }
};
constexpr char kAz[] = "az", kCia402[] = "cia402", kTcp[] = "tcp", kRtu[] = "rtu";
using AzTcpFixture = ModbusFixture<kAz, kTcp>;
using AzRtuFixture = ModbusFixture<kAz, kRtu>;
using Cia402TcpFixture = ModbusFixture<kCia402, kTcp>;
using Cia402RtuFixture = ModbusFixture<kCia402, kRtu>;

struct PymodbusFixture {
  test::PymodbusRig rig;
  hw::Axis& axis() { return *rig.axis; }
  double near_target() const { return 2; }   // real time: 20 deg/s
  double far_target() const { return 15; }
  double short_wait_s() const { return 0.1; }
  void raise_alarm() {  // the peer's test register (pymodbus_az_drive.py)
    gantry::drivers::ModbusLinkOptions o;
    o.transport = gantry::drivers::ModbusTcp{"127.0.0.1", rig.port};
    gantry::drivers::ModbusLink link(o, "test");
    REQUIRE(link.write(0x00F0, {0, 0x30}));
  }
};

struct GrblFixture {
  test::GrblRig rig;
  hw::Axis& axis() { return *rig.x; }
  double near_target() const { return 10; }
  double far_target() const { return 115; }
  double short_wait_s() const { return 0.5; }
  void raise_alarm() {
    rig.peer->inject(peers::GrblPeer::Fault::hard_limit);
    for (int i = 0; i < 100 && !rig.x->state()->alarm; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
};

template <class F>
void home(F& f) {
  hw::Axis& a = f.axis();
  if (a.state()->alarm) REQUIRE(a.reset_alarm());
  REQUIRE(a.start_homing());
  const auto w = a.wait_idle(120);
  INFO((w ? std::string() : w.fault().describe()));
  REQUIRE(w);
}

// ---- cameras ----

struct SimCameraFixture {
  test::SimRig sim{test::sim_config_json(0)};
  gantry::sim::SimCamera c{sim.world, sim.config.camera};
  hw::Camera& camera() { return c; }
  void drop_frames(bool on) {
    if (on) sim.world->faults().add({"camera", gantry::sim::InjectedFault::dropped_frame, sim.world->faults().count("camera") + 1, 0});
  }
};

struct GigeCameraFixture {
  test::GigeRig rig;
  hw::Camera& camera() { return *rig.cam; }
  void drop_frames(bool on) { rig.peer.set_lost_packet_ratio(on ? 1.0 : 0.0); }
};

// ---- lights ----

struct SimLightFixture {
  test::SimRig sim{test::sim_config_json(0)};
  gantry::sim::SimLight l{sim.world, sim.config.light};
  hw::Light& light() { return l; }
  hw::Clock& clock() { return sim.world->clock(); }
  void fail_lamp() { sim.world->faults().add({"light", gantry::sim::InjectedFault::failure, 0, 1.0}); }
};

struct SerialLightFixture {
  test::LightRig rig;
  hw::Light& light() { return *rig.light; }
  hw::Clock& clock() { return rig.sim.world->clock(); }
  void fail_lamp() { rig.sim.world->faults().add({"light", gantry::sim::InjectedFault::failure, 0, 1.0}); }
};

}  // namespace

TEMPLATE_TEST_CASE("axis contract: homing first, soft limits, moves, timeouts, stop from any state, alarm and reset",
                   "[contract][axis][loopback]", SimAxisFixture, AzTcpFixture, AzRtuFixture, Cia402TcpFixture,
                   Cia402RtuFixture, PymodbusFixture, GrblFixture) {
  TestType f;
  hw::Axis& a = f.axis();
  const hw::AxisSpec spec = a.spec();
  REQUIRE(a.connect());
  // Moves before homing are refused as not ready; every fault names the axis.
  auto s = a.start_move(f.near_target());
  REQUIRE(!s);
  CHECK(s.fault().kind == hw::FaultKind::not_ready);
  CHECK(s.fault().device == spec.name);
  home(f);
  auto st = a.state().value();
  CHECK(st.homed);
  CHECK(!st.moving);
  CHECK(std::abs(st.position - spec.home_position) <= spec.tolerance);
  // Targets outside the soft limits (or not numbers) are refused with the value and the limits.
  for (const double bad : {spec.max + 1, spec.min - 1, std::numeric_limits<double>::quiet_NaN()}) {
    s = a.start_move(bad);
    REQUIRE(!s);
    CHECK(s.fault().kind == hw::FaultKind::invalid_argument);
    CHECK(s.fault().device == spec.name);
    CHECK_THAT(s.fault().message, Contains("outside the soft limits"));
  }
  // A move reaches its target within the tolerance and reads back.
  REQUIRE(a.start_move(f.near_target()));
  REQUIRE(a.wait_idle(60));
  st = a.state().value();
  CHECK(std::abs(st.position - f.near_target()) <= spec.tolerance);
  CHECK(st.target == Approx(f.near_target()));
  REQUIRE(a.stop());  // stop when still
  // A wait shorter than the move times out; the axis goes on until stopped.
  REQUIRE(a.start_move(f.far_target()));
  const auto w = a.wait_idle(f.short_wait_s());
  REQUIRE(!w);
  CHECK(w.fault().kind == hw::FaultKind::timeout);
  CHECK(w.fault().device == spec.name);
  CHECK(a.state()->moving);
  REQUIRE(a.stop());
  REQUIRE(a.wait_idle(10));
  st = a.state().value();
  CHECK(!st.moving);
  CHECK(st.position > f.near_target());
  CHECK(st.position < f.far_target());
  // Stop while homing.
  REQUIRE(a.start_homing());
  REQUIRE(a.stop());
  CHECK(!a.state()->moving);
  home(f);
  // An alarm is read with the device's words, refuses moves, and is cleared by the reset.
  f.raise_alarm();
  st = a.state().value();
  CHECK(st.alarm);
  CHECK(!st.alarm_text.empty());
  s = a.start_move(f.near_target());
  REQUIRE(!s);
  CHECK(s.fault().kind == hw::FaultKind::alarm);
  CHECK(s.fault().device == spec.name);
  REQUIRE(a.reset_alarm());
  CHECK(!a.state()->alarm);
  if (!a.state()->homed) home(f);
  REQUIRE(a.start_move(f.near_target()));
  REQUIRE(a.wait_idle(60));
}

TEMPLATE_TEST_CASE("camera contract: validated settings with value and bound, grab timeout, frame ids and drops",
                   "[contract][camera][loopback]", SimCameraFixture, GigeCameraFixture) {
  TestType f;
  hw::Camera& c = f.camera();
  REQUIRE(c.connect());
  const auto l = c.limits().value();
  REQUIRE(l.width_px > 0);
  REQUIRE(l.exposure_min_us < l.exposure_max_us);
  REQUIRE(!l.formats.empty());
  CHECK(c.info());
  auto s = c.set_exposure_us(l.exposure_min_us / 2);
  REQUIRE(!s);
  CHECK(s.fault().kind == hw::FaultKind::invalid_argument);
  CHECK(s.fault().device == "camera");
  CHECK_THAT(s.fault().message, Contains("ExposureTime") && Contains("outside ["));
  s = c.set_gain_db(l.gain_max_db + 1);
  REQUIRE(!s);
  CHECK_THAT(s.fault().message, Contains("Gain") && Contains("outside ["));
  s = c.set_region({l.width_px - 8, 0, 64, 64});
  REQUIRE(!s);
  CHECK_THAT(s.fault().message, Contains("outside the sensor"));
  // A grab with nothing triggered ends within its timeout.
  CHECK(!c.grab(0.5));
  REQUIRE(c.set_pixel_format(l.formats.front()));
  const hw::Region r{64, 32, 64, 32};
  REQUIRE(c.set_region(r));
  REQUIRE(c.set_exposure_us(std::max(l.exposure_min_us, 100.0)));
  REQUIRE(c.set_gain_db(l.gain_min_db));
  std::uint64_t last = 0;
  for (int i = 0; i < 3; ++i) {
    REQUIRE(c.trigger());
    const auto fr = c.grab(2.0);
    REQUIRE(fr);
    CHECK(fr->region == r);
    CHECK(fr->pixels.size() == 64u * 32u);
    CHECK(fr->checksum == hw::frame_checksum(fr->pixels));
    CHECK(fr->id > last);
    last = fr->id;
  }
  // Standby between scans; the next trigger gives a frame as before.
  REQUIRE(c.standby());
  REQUIRE(c.trigger());
  const auto woken = c.grab(2.0);
  REQUIRE(woken);
  CHECK(woken->region == r);
  CHECK(woken->id > last);
  last = woken->id;
  // A frame lost in transport: the grab fails in bounded time and the loss is counted.
  const auto before = c.stats().value();
  f.drop_frames(true);
  REQUIRE(c.trigger());
  CHECK(!c.grab(0.5));
  f.drop_frames(false);
  const auto after = c.stats().value();
  CHECK(after.dropped + after.incomplete > before.dropped + before.incomplete);
  REQUIRE(c.trigger());
  const auto again = c.grab(2.0);
  REQUIRE(again);
  CHECK(again->id > last);
}

TEMPLATE_TEST_CASE("light contract: intensity validated, on/off and warm-up time, lamp failure", "[contract][light][loopback]",
                   SimLightFixture, SerialLightFixture) {
  TestType f;
  hw::Light& l = f.light();
  REQUIRE(l.connect());
  CHECK(l.info());
  CHECK(!l.state()->on);
  for (const double bad : {0.0, 1.5, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    const auto s = l.set_intensity(bad);
    REQUIRE(!s);
    CHECK(s.fault().kind == hw::FaultKind::invalid_argument);
    CHECK(s.fault().device == "light");
    CHECK_THAT(s.fault().message, Contains("outside (0, 1]"));
  }
  REQUIRE(l.set_intensity(0.5));
  REQUIRE(l.set_on(true));
  f.clock().wait_s(20);
  auto st = l.state().value();
  CHECK(st.on);
  CHECK(st.intensity == Approx(0.5));
  CHECK(st.on_time_s >= 19);
  CHECK(st.lamp_ok);
  REQUIRE(l.set_on(false));
  st = l.state().value();
  CHECK(!st.on);
  CHECK(st.on_time_s == 0);
  f.fail_lamp();
  st = l.state().value();
  CHECK(!st.lamp_ok);
  CHECK(!st.fault_text.empty());
  const auto on = l.set_on(true);
  REQUIRE(!on);
  CHECK(on.fault().kind == hw::FaultKind::alarm);
}
