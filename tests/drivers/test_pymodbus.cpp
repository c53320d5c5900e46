// The Modbus axis driver against an AZ-style drive the project did not write (pymodbus).
#include <catch2/catch.hpp>

#include <thread>

#include "drivers/config/modbus_config.h"
#include "drivers/modbus_axis.h"
#include "peer_rig.h"
#include "subprocess.h"

using Catch::Matchers::Contains;
namespace hw = gantry::hw;

namespace {

struct PymodbusRig {
  int port = test::free_port();
  test::Subprocess peer;
  gantry::GantryConfig config;
  std::unique_ptr<hw::Axis> axis;
  explicit PymodbusRig(std::vector<std::string> extra = {})
      : peer(args(port, extra), std::filesystem::temp_directory_path() / ("pymodbus-" + std::to_string(port) + ".log")),
        config(gantry::parse_gantry_config(test::sim_config_json(), "sim-test.json")) {
    if (!test::wait_for_port(port, 20)) throw std::runtime_error("the pymodbus drive did not start: " + peer.log());
    const nlohmann::json p = {{"type", "modbus"}, {"tcp", "127.0.0.1:" + std::to_string(port)}, {"slave", 1},
                              {"register_map", "drives/oriental-az.json"}, {"counts_per_unit", 100},
                              {"response_timeout_s", 0.5}, {"retries", 2}};
    const auto c = gantry::drivers::config::parse_modbus_axis(gantry::ConfigNode(p, "test.json", "/axes/0/backend"), test::config_dir());
    axis = gantry::drivers::make_modbus_axis(config.axis("light_az"), c.axis,
                                             std::make_shared<gantry::drivers::ModbusLink>(c.link, "light_az"), c.map,
                                             std::make_shared<hw::SteadyClock>());
  }
  static std::vector<std::string> args(int port, const std::vector<std::string>& extra) {
    std::vector<std::string> a = {"/usr/bin/python3", (test::source_dir() / "tests/drivers/pymodbus_az_drive.py").string(),
                                  "--port", std::to_string(port), "--lifetime", "120"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
};

}  // namespace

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
