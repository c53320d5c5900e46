#pragma once
// A Modbus axis driver against a drive emulator (AZ or CiA 402) over TCP on 127.0.0.1 or RTU on a
// socat pty pair, with the simulated motor behind the emulator.
#include <memory>
#include <optional>
#include <string>

#include "drivers/config/modbus_config.h"
#include "drivers/modbus_axis.h"
#include "peer_rig.h"
#include "sim/peers/drive_peers.h"
#include "sim/peers/pty_pair.h"

namespace test {

struct ModbusRig {
  SimRig sim;
  std::shared_ptr<gantry::sim::SimAxis> motor;
  std::shared_ptr<gantry::sim::peers::DrivePeer> drive;
  std::unique_ptr<gantry::sim::peers::TempDir> dir;
  std::unique_ptr<gantry::sim::peers::PtyPair> pty;
  std::unique_ptr<gantry::sim::peers::ModbusServer> server;
  std::shared_ptr<gantry::drivers::ModbusLink> link;
  std::unique_ptr<gantry::hw::Axis> axis;

  // family "az" | "cia402", transport "tcp" | "rtu"; `extra` overrides the driver's backend parameters.
  ModbusRig(const std::string& family, const std::string& transport, nlohmann::json extra = {},
            const nlohmann::json& config = sim_config_json(), const std::string& axis_name = "light_az", int peer_slave = 1)
      : sim(config) {
    namespace peers = gantry::sim::peers;
    motor = sim.motor(axis_name);
    gantry::drivers::CountScale scale;
    scale.counts_per_unit = 100;
    drive = family == "cia402" ? peers::make_cia402_drive(motor, scale) : peers::make_az_drive(motor, scale);
    nlohmann::json p = {{"type", "modbus"}, {"slave", 1},
                        {"register_map", "drives/" + std::string(family == "cia402" ? "cia402.json" : "oriental-az.json")},
                        {"counts_per_unit", 100}, {"response_timeout_s", 0.1}, {"retries", 2}};
    if (transport == "rtu") {
      dir = std::make_unique<peers::TempDir>("gantry-test");
      pty = std::make_unique<peers::PtyPair>(dir->path(), "drive");
      server = std::make_unique<peers::ModbusServer>(peers::SerialDevice{pty->peer().string(), 115200, 'N', 8, 1}, peer_slave, drive);
      p["rtu"] = {{"device", pty->device().string()}, {"baud", 115200}, {"parity", "none"}};
    } else {
      server = std::make_unique<peers::ModbusServer>(peers::TcpListen{}, peer_slave, drive);
    }
    server->start();
    if (transport != "rtu") p["tcp"] = server->endpoint();
    for (auto& [k, v] : extra.items()) p[k] = v;
    const gantry::ConfigNode n(p, "test.json", "/axes/0/backend");
    const auto c = gantry::drivers::config::parse_modbus_axis(n, config_dir());
    link = std::make_shared<gantry::drivers::ModbusLink>(c.link, axis_name);
    axis = gantry::drivers::make_modbus_axis(sim.config.axis(axis_name), c.axis, link, c.map, sim.clock());
  }

  // Connected and homed.
  void ready() {
    if (!axis->connect()) throw std::runtime_error("connect failed");
    if (!axis->start_homing() || !axis->wait_idle(60)) throw std::runtime_error("homing failed");
  }
};

}  // namespace test
