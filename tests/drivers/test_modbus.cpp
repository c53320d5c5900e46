#include <catch2/catch.hpp>

#include <thread>

#include "drivers/config/modbus_config.h"
#include "drivers/modbus_axis.h"
#include "peer_rig.h"
#include "sim/peers/drive_peers.h"

using Catch::Matchers::Contains;
namespace hw = gantry::hw;
namespace peers = gantry::sim::peers;

namespace {

struct ModbusRig {
  test::SimRig sim;
  std::shared_ptr<gantry::sim::SimAxis> motor;
  std::shared_ptr<peers::DrivePeer> drive;
  std::unique_ptr<peers::ModbusServer> server;
  std::unique_ptr<hw::Axis> axis;

  ModbusRig(const std::string& family, const std::string& axis_name = "light_az", nlohmann::json extra = {}) {
    motor = sim.motor(axis_name);
    gantry::drivers::CountScale scale;
    scale.counts_per_unit = 100;
    drive = family == "cia402" ? peers::make_cia402_drive(motor, scale) : peers::make_az_drive(motor, scale);
    server = std::make_unique<peers::ModbusServer>(peers::TcpListen{}, 1, drive);
    server->start();
    nlohmann::json p = {{"type", "modbus"}, {"tcp", server->endpoint()}, {"slave", 1},
                        {"register_map", "drives/" + std::string(family == "cia402" ? "cia402.json" : "oriental-az.json")},
                        {"counts_per_unit", 100}, {"response_timeout_s", 0.1}, {"retries", 2}};
    for (auto& [k, v] : extra.items()) p[k] = v;
    const gantry::ConfigNode n(p, "test.json", "/axes/0/backend");
    const auto c = gantry::drivers::config::parse_modbus_axis(n, test::config_dir());
    axis = gantry::drivers::make_modbus_axis(sim.config.axis(axis_name), c.axis,
                                             std::make_shared<gantry::drivers::ModbusLink>(c.link, axis_name), c.map,
                                             sim.clock());
  }
};

}  // namespace

TEST_CASE("modbus AZ drive over TCP: home, move, read back", "[modbus][loopback]") {
  ModbusRig r("az");
  auto& ax = *r.axis;
  REQUIRE(ax.connect());
  const auto refused = ax.start_move(10);
  REQUIRE(!refused);
  CHECK(refused.fault().kind == hw::FaultKind::not_ready);
  CHECK(refused.fault().device == "light_az");
  REQUIRE(ax.start_homing());
  REQUIRE(ax.wait_idle(60));
  CHECK(ax.state()->homed);
  REQUIRE(ax.start_move(90));
  REQUIRE(ax.wait_idle(60));
  const auto st = ax.state().value();
  CHECK(std::abs(st.position - 90) < 0.05);
  CHECK(std::abs(r.motor->true_position() - 90) < 0.05);
  const auto out = ax.start_move(250);
  REQUIRE(!out);
  CHECK_THAT(out.fault().describe(), Contains("light_az: invalid argument: target 250.0000 outside the soft limits"));
}

TEST_CASE("modbus CiA 402 drive over TCP: enable, home, move, identity", "[modbus][loopback]") {
  ModbusRig r("cia402");
  auto& ax = *r.axis;
  REQUIRE(ax.connect());
  REQUIRE(ax.start_homing());
  REQUIRE(ax.wait_idle(60));
  CHECK(ax.state()->homed);
  REQUIRE(ax.start_move(-45));
  REQUIRE(ax.wait_idle(60));
  CHECK(std::abs(ax.state()->position + 45) < 0.05);
  const auto info = ax.info();
  REQUIRE(info);
  CHECK_THAT(info->vendor, Contains("0x00000A55"));
  CHECK_THAT(info->link, Contains("modbus tcp 127.0.0.1:"));
}
