// gantry-peer: one emulated Modbus drive in a process of its own, over an axis of a simulated gantry
// config, for trying a drive configuration by hand and for tests that kill a peer mid-move:
//   gantry-peer --config config/sim.json --axis light_az --family az --tcp 127.0.0.1:15020
//   gantry-peer --config config/sim.json --axis cam_el --family cia402 --rtu /tmp/x/cam_el.peer
// It stops on SIGTERM or SIGINT, after --lifetime seconds, or when the process that started it ends.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include <CLI/CLI.hpp>

#include "brdf/analytic/generator.h"
#include "gantry/config.h"
#include "gantry/hw/count_scale.h"
#include "sim/peers/drive_peers.h"
#include "sim/peers/modbus_server.h"
#include "sim/sim_axis.h"
#include "sim/world.h"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gantry-peer - one emulated Modbus drive over a simulated axis"};
  std::string config, axis, family = "az", tcp, rtu, parity = "even";
  int slave = 1, baud = 19200;
  double counts_per_unit = 100, time_scale = 1, lifetime_s = 300;
  app.add_option("--config", config, "Gantry description whose axis the drive moves (its backend: the sim parameters)")->required();
  app.add_option("--axis", axis, "The axis")->required();
  app.add_option("--family", family, "az | cia402")->check(CLI::IsMember({"az", "cia402"}))->capture_default_str();
  app.add_option("--tcp", tcp, "Listen on HOST:PORT (127.0.0.1 only)");
  app.add_option("--rtu", rtu, "Serve Modbus RTU on this serial device (a pty's peer end)");
  app.add_option("--baud", baud, "RTU baud rate")->capture_default_str();
  app.add_option("--parity", parity, "RTU parity: none | even | odd")->check(CLI::IsMember({"none", "even", "odd"}))->capture_default_str();
  app.add_option("--slave", slave, "Slave id")->check(CLI::Range(1, 247))->capture_default_str();
  app.add_option("--counts-per-unit", counts_per_unit, "Drive counts per degree or millimetre")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--time-scale", time_scale, "Real seconds per simulated second")->check(CLI::Range(0.001, 10.0))->capture_default_str();
  app.add_option("--lifetime", lifetime_s, "Stop after this many seconds")->check(CLI::Range(0.1, 86400.0))->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (tcp.empty() == rtu.empty()) {
    std::fprintf(stderr, "gantry-peer: give exactly one of --tcp and --rtu\n");
    return 2;
  }
  try {
    auto j = gantry::read_json_file(config);
    j["simulation"]["time_scale"] = time_scale;
    j["simulation"].erase("peers");
    const gantry::GantryConfig g = gantry::parse_gantry_config(j, config);
    if (g.axis_index(axis) < 0) throw gantry::ConfigError(config + ": no axis " + axis);
    auto world = std::make_shared<gantry::sim::SimWorld>(
        g, std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(0, 1)));
    auto motor = std::make_shared<gantry::sim::SimAxis>(world, g.axis(axis));
    gantry::hw::CountScale scale;
    scale.counts_per_unit = counts_per_unit;
    auto drive = family == "az" ? gantry::sim::peers::make_az_drive(motor, scale) : gantry::sim::peers::make_cia402_drive(motor, scale);
    std::unique_ptr<gantry::sim::peers::ModbusServer> server;
    if (!tcp.empty()) {
      const auto colon = tcp.rfind(':');
      if (colon == std::string::npos) throw gantry::ConfigError("--tcp " + tcp + ": not HOST:PORT");
      server = std::make_unique<gantry::sim::peers::ModbusServer>(
          gantry::sim::peers::TcpListen{tcp.substr(0, colon), std::stoi(tcp.substr(colon + 1))}, slave, drive);
    } else {
      const char p = parity == "none" ? 'N' : parity == "even" ? 'E' : 'O';
      server = std::make_unique<gantry::sim::peers::ModbusServer>(gantry::sim::peers::SerialDevice{rtu, baud, p, 8, 1}, slave, drive);
    }
    server->start();
    std::printf("gantry-peer: %s drive for %s at %s, slave %d\n", family.c_str(), axis.c_str(), server->endpoint().c_str(), slave);
    std::fflush(stdout);
    signal(SIGTERM, on_signal);
    signal(SIGINT, on_signal);
    const pid_t parent = getppid();
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(lifetime_s);
    while (!g_stop && std::chrono::steady_clock::now() < end && getppid() == parent)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    server->stop();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gantry-peer: %s\n", e.what());
    return 2;
  }
}
