// The Modbus axis driver against an AZ-style drive the project did not write (pymodbus).
#include <catch2/catch.hpp>

#include <thread>

#include "drivers/config/modbus_config.h"
#include "drivers/modbus_axis.h"
#include "pymodbus_rig.h"

using Catch::Matchers::Contains;
using test::PymodbusRig;
namespace hw = gantry::hw;


TEST_CASE("pymodbus AZ drive: the driver homes, moves and reads back through an independent server", "[modbus][pymodbus][loopback]") {
  PymodbusRig r;
  auto& ax = *r.axis;
  REQUIRE(ax.connect());
  CHECK(!ax.state()->homed);
  CHECK(std::abs(ax.state()->position - 5.0) < 1e-9);  // 500 steps at 100 steps/deg
  REQUIRE(!ax.start_move(3));
  REQUIRE(ax.start_homing());
  REQUIRE(ax.wait_idle(30));
  CHECK(ax.state()->homed);
  CHECK(std::abs(ax.state()->position) < 1e-9);
  REQUIRE(ax.start_move(-7.5));
  CHECK(ax.state()->moving);
  REQUIRE(ax.wait_idle(30));
  CHECK(ax.state()->position == Approx(-7.5).margin(0.01));
  REQUIRE(ax.start_move(12.25));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  REQUIRE(ax.stop());
  REQUIRE(ax.wait_idle(5));
  const double stopped = ax.state()->position;
  CHECK(stopped > -7.5);
  CHECK(stopped < 12.25);
}

TEST_CASE("pymodbus AZ drive: a stall is read as the drive's alarm and cleared by the alarm reset", "[modbus][pymodbus][loopback]") {
  PymodbusRig r({"--stall-on-move", "1"});
  auto& ax = *r.axis;
  REQUIRE(ax.connect());
  REQUIRE(ax.start_homing());
  REQUIRE(ax.wait_idle(30));
  REQUIRE(ax.start_move(10));
  const auto w = ax.wait_idle(30);
  REQUIRE(!w);
  CHECK(w.fault().kind == hw::FaultKind::alarm);
  CHECK_THAT(w.fault().describe(), Contains("light_az: alarm: 0x10 excessive position deviation"));
  CHECK(!ax.state()->homed);
  REQUIRE(ax.reset_alarm());
  CHECK(!ax.state()->alarm);
  REQUIRE(ax.start_homing());
  REQUIRE(ax.wait_idle(30));
  REQUIRE(ax.start_move(2));
  REQUIRE(ax.wait_idle(30));
}
