// Protocol latencies of the drivers against their peers on this machine, and the dry run over real
// protocols against the in-process one (docs/benchmarks.md, "Drivers and protocol peers"):
//   build/bin/bench_protocols [--runs N] [--skip-dry-run]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "brdf/analytic/generator.h"
#include "drivers/aravis_camera.h"
#include "drivers/config/modbus_config.h"
#include "drivers/config/serial_config.h"
#include "drivers/grbl.h"
#include "drivers/modbus_axis.h"
#include "gantryd/engine/dry_run.h"
#include "sim/peers/drive_peers.h"
#include "sim/peers/gige_camera_peer.h"
#include "sim/peers/grbl_peer.h"
#include "sim/peers/modbus_server.h"
#include "sim/peers/pty_pair.h"
#include "sim/sim_axis.h"
#include "sim/sim_camera.h"
#include "sim/world.h"

namespace hw = gantry::hw;
namespace peers = gantry::sim::peers;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

struct Stats {
  double median_ms, p99_ms, mean_ms;
};

Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  return {v[v.size() / 2] * 1e3, v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * v.size()))] * 1e3, sum / v.size() * 1e3};
}

template <class F>
Stats time_each(int n, F f) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return stats(t);
}

void row(const char* what, const Stats& s, int n) {
  std::printf("| %-44s | %8.3f | %8.3f | %8.3f | %6d |\n", what, s.median_ms, s.p99_ms, s.mean_ms, n);
}

nlohmann::json sim_json() {
  auto j = gantry::read_json_file((fs::path(GANTRY_SOURCE_DIR) / "config/sim.json").string());
  j["simulation"]["time_scale"] = 1.0;
  j["axes"][0]["backend"]["positioning_error_sd"] = 0;
  j["camera"]["backend"]["readout_s"] = 0;  // the protocol alone, not the simulated sensor's readout
  return j;
}

void modbus(int runs) {
  const auto cfg = gantry::parse_gantry_config(sim_json(), "sim.json");
  auto world = std::make_shared<gantry::sim::SimWorld>(cfg, std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(0, 1)));
  peers::TempDir dir("gantry-bench");
  for (const std::string family : {"az", "cia402"})
    for (const std::string transport : {"tcp", "rtu"}) {
      auto motor = std::make_shared<gantry::sim::SimAxis>(world, cfg.axis("light_az"));
      gantry::drivers::CountScale scale;
      scale.counts_per_unit = 1000;
      auto drive = family == "az" ? peers::make_az_drive(motor, scale) : peers::make_cia402_drive(motor, scale);
      std::unique_ptr<peers::PtyPair> pty;
      std::unique_ptr<peers::ModbusServer> server;
      nlohmann::json p = {{"type", "modbus"}, {"register_map", "drives/" + std::string(family == "az" ? "oriental-az.json" : "cia402.json")},
                          {"counts_per_unit", 1000}, {"poll_interval_s", 0.001}};
      if (transport == "tcp") {
        server = std::make_unique<peers::ModbusServer>(peers::TcpListen{}, 1, drive);
        server->start();
        p["tcp"] = server->endpoint();
      } else {
        pty = std::make_unique<peers::PtyPair>(dir.path(), family + "-rtu");
        server = std::make_unique<peers::ModbusServer>(peers::SerialDevice{pty->peer().string(), 115200, 'N', 8, 1}, 1, drive);
        server->start();
        p["rtu"] = {{"device", pty->device().string()}, {"baud", 115200}, {"parity", "none"}};
      }
      const auto c = gantry::drivers::config::parse_modbus_axis(gantry::ConfigNode(p, "bench", "/b"), fs::path(GANTRY_SOURCE_DIR) / "config");
      auto link = std::make_shared<gantry::drivers::ModbusLink>(c.link, "light_az");
      auto axis = gantry::drivers::make_modbus_axis(cfg.axis("light_az"), c.axis, link, c.map, std::shared_ptr<hw::Clock>(world, &world->clock()));
      if (!axis->connect() || !axis->start_homing() || !axis->wait_idle(60)) {
        std::printf("| %s %s: set-up failed |\n", family.c_str(), transport.c_str());
        continue;
      }
      if (family == "az") {
        const auto s = time_each(runs, [&] { (void)link->read(0x007E, 2); });
        row(("Modbus read, 2 registers, " + transport).c_str(), s, runs);
      }
      const double here = axis->state()->position;
      const auto m = time_each(runs / 10, [&] {
        (void)axis->start_move(here);
        (void)axis->wait_idle(10);
      });
      row(("move round trip (no travel), " + family + " " + transport).c_str(), m, runs / 10);
      server->stop();
    }
}

void grbl(int runs) {
  const auto cfg = gantry::parse_gantry_config(sim_json(), "sim.json");
  auto world = std::make_shared<gantry::sim::SimWorld>(cfg, std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(0, 1)));
  peers::TempDir dir("gantry-bench");
  peers::PtyPair pty(dir.path(), "grbl");
  peers::GrblPeer peer(pty.peer().string(), {{'X', std::make_shared<gantry::sim::SimAxis>(world, cfg.axis("tile_slide")), {}}});
  peer.start();
  const nlohmann::json c = {{"type", "grbl"}, {"serial", {{"device", pty.device().string()}, {"backend", "termios"}}}};
  auto ctrl = gantry::drivers::make_grbl_controller(gantry::drivers::config::parse_grbl_controller(gantry::ConfigNode(c, "bench", "/c")), "grbl0");
  gantry::drivers::GrblAxisOptions o;
  auto axis = gantry::drivers::make_grbl_axis(cfg.axis("tile_slide"), o, ctrl, std::shared_ptr<hw::Clock>(world, &world->clock()));
  if (!axis->connect()) return;
  const auto s = time_each(runs, [&] { (void)axis->state(); });
  row("GRBL status report round trip", s, runs);
}

void camera(int runs) {
  const auto cfg = gantry::parse_gantry_config(sim_json(), "sim.json");
  auto world = std::make_shared<gantry::sim::SimWorld>(cfg, std::make_shared<brdf::analytic::AnalyticMaterial>(brdf::analytic::generate_material(0, 1)));
  auto sensor = std::make_shared<gantry::sim::SimCamera>(world, cfg.camera);
  peers::GigeCameraPeer peer("127.0.0.1", "BENCH1", sensor, cfg.camera);
  peer.start();
  gantry::drivers::AravisCameraOptions o;
  o.id = "127.0.0.1";
  o.packet_size = 9000;
  auto cam = gantry::drivers::make_aravis_camera(o, std::make_shared<hw::SteadyClock>());
  if (!cam->connect() || !cam->set_pixel_format(hw::PixelFormat::bayer_rg12) || !cam->set_exposure_us(20)) return;
  for (const hw::Region r : {hw::Region{600, 480, 64, 64}, hw::Region{0, 0, 1280, 1024}}) {
    if (!cam->set_region(r)) return;
    (void)cam->trigger();
    (void)cam->grab(2);
    const int n = r.width > 100 ? runs / 20 : runs / 4;
    const auto s = time_each(n, [&] {
      (void)cam->trigger();
      (void)cam->grab(2);
    });
    row(("Aravis trigger to frame, " + std::to_string(r.width) + "x" + std::to_string(r.height) + " BayerRG12").c_str(), s, n);
  }
}

void dry_runs() {
  std::printf("\n| dry run (20 samples, default model, analytic:1001) | wall [s] | scan [s, simulated] | mapped RMSE | noise-free |\n");
  std::printf("|---|---|---|---|---|\n");
  for (const std::string config : {"sim.json", "sim-protocols.json"}) {
    gantry::daemon::DryRunOptions o;
    o.config = fs::path(GANTRY_SOURCE_DIR) / "config" / config;
    o.model = gantry::daemon::default_model_path();
    o.request.samples = 20;
    o.request.render = false;
    o.out = fs::temp_directory_path() / ("gantry-bench-dry-" + std::to_string(::getpid()));
    const auto t0 = Clock::now();
    const auto r = gantry::daemon::dry_run(o);
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("| %s | %.1f | %.1f | %.4f | %.4f |\n", config.c_str(), wall, r.report["times"]["total_s"].get<double>(), r.mapped_rmse,
                r.mapped_rmse_noise_free);
    fs::remove_all(o.out);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 2000;
  bool dry = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::max(20, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--skip-dry-run")) dry = false;
    else {
      std::fprintf(stderr, "usage: bench_protocols [--runs N] [--skip-dry-run]\n");
      return 2;
    }
  }
  std::printf("| operation | median [ms] | p99 [ms] | mean [ms] | runs |\n|---|---|---|---|---|\n");
  modbus(runs);
  grbl(runs);
  camera(runs);
  if (dry) dry_runs();
  return 0;
}
